// The pair and wall loops, written once and instantiated per combination of laws: the inner loop
// carries no branch on the physics model and no virtual call. A dry instantiation (NoCohesion)
// compiles to the loop without any bridge state, a frictionless one (Frictionless) to the loop
// without spins, springs or torques.
#pragma once

#include <cstdint>
#include <vector>

#include "dem/laws/cohesion.hpp"
#include "dem/laws/contact.hpp"
#include "neighbor_list.hpp"
#include "particle_store.hpp"
#include "walls.hpp"

namespace dem {

// Watches overlaps inside the loops at the cost of one compare per contact.
struct OverlapMonitor {
  double alarm_overlap_m = 0;  // an overlap above this is reported
  double max_overlap_m = 0;    // since construction
  bool alarmed = false;
  std::int64_t alarm_particle_id = 0;
  double alarm_overlap = 0;

  void observe(double overlap_m, std::int64_t particle_id) {
    if (overlap_m > max_overlap_m) max_overlap_m = overlap_m;
    if (overlap_m > alarm_overlap_m && !alarmed) {
      alarmed = true;
      alarm_particle_id = particle_id;
      alarm_overlap = overlap_m;
    }
  }
};

class ForceKernel {
 public:
  virtual ~ForceKernel() = default;
  // Overwrites the particles' contact forces and torques; tangential springs advance by
  // v_t * dt.
  virtual void compute(ParticleStore& p, NeighborList& list, const Walls& walls, double dt,
                       double periodic_length_y_m, OverlapMonitor& monitor) const = 0;
  // False when no contact can exert a torque: the spins are then constant.
  virtual bool exerts_torques() const = 0;
};

template <class Law, class Rolling, class Cohesion, class Friction>
class ContactForceKernel final : public ForceKernel {
 public:
  using Params = ContactParams<Law, Rolling, Friction>;
  using CohesionParams = typename Cohesion::Params;

  ContactForceKernel(Params particle_particle, Params particle_wall,
                     CohesionParams cohesion_particle_particle, CohesionParams cohesion_particle_wall)
      : particle_particle_(particle_particle),
        particle_wall_(particle_wall),
        cohesion_particle_particle_(cohesion_particle_particle),
        cohesion_particle_wall_(cohesion_particle_wall) {}

  bool exerts_torques() const override { return Friction::enabled; }

  void compute(ParticleStore& p, NeighborList& list, const Walls& walls, double dt,
               double periodic_length_y_m, OverlapMonitor& monitor) const override {
    const std::size_t n = p.size();
    for (auto* column : {&p.fx, &p.fy, &p.fz, &p.tx, &p.ty, &p.tz}) {
      std::fill(column->begin(), column->end(), 0.0);
    }
    if constexpr (Cohesion::enabled) stretched_bridges_.clear();

    for (std::size_t i = 0; i < n; ++i) {
      const double xi = p.x[i], yi = p.y[i], zi = p.z[i], ri = p.radius[i], mi = p.mass[i];
      const Vec3 vi{p.vx[i], p.vy[i], p.vz[i]};
      Vec3 wi{};
      if constexpr (Friction::enabled) wi = {p.wx[i], p.wy[i], p.wz[i]};
      Vec3 force_i{}, torque_i{};
      for (std::int32_t k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
        const std::int32_t j = list.neighbors[k];
        const double dx = xi - p.x[j];
        const double dy = yi - p.y[j] + list.image[k] * periodic_length_y_m;
        const double dz = zi - p.z[j];
        const double distance2 = dx * dx + dy * dy + dz * dz;
        const double rj = p.radius[j];
        const double contact_distance = ri + rj;
        if (distance2 >= contact_distance * contact_distance) {
          if constexpr (Friction::enabled) list.spring[k] = Vec3{};
          if constexpr (Cohesion::enabled) {
            // A bridge forms when the surfaces touch (h <= 0: exact tangency counts) and lives
            // until its gap exceeds the rupture distance; the gap's force is the second pass's.
            if (distance2 == contact_distance * contact_distance || list.bridge[k]) {
              stretched_bridges_.push_back({static_cast<std::int32_t>(i), k});
            }
          }
          continue;
        }
        const double distance = std::sqrt(distance2);
        const double inv_distance = 1 / distance;
        ContactGeometry g;
        g.normal = {dx * inv_distance, dy * inv_distance, dz * inv_distance};
        g.overlap_m = contact_distance - distance;
        g.lever_i_m = ri;
        g.lever_j_m = rj;
        g.effective_radius_m = ri * rj / contact_distance;
        const double mj = p.mass[j];
        g.effective_mass_kg = mi * mj / (mi + mj);
        monitor.observe(g.overlap_m, p.id[i]);
        const Vec3 vj{p.vx[j], p.vy[j], p.vz[j]};
        Vec3 wj{};
        if constexpr (Friction::enabled) wj = {p.wx[j], p.wy[j], p.wz[j]};
        const ContactResult r =
            evaluate_contact(g, ContactMotion{vi, vj, wi, wj}, particle_particle_, dt, list.spring[k]);
        Vec3 force = r.force_on_i;
        if constexpr (Cohesion::enabled) {
          list.bridge[k] = 1;
          // Mikami's R for unequal spheres is 2R* (R for equal ones).
          force += Cohesion::touching_normal_force_n(cohesion_particle_particle_,
                                                     2 * g.effective_radius_m, g.effective_radius_m,
                                                     dot(vi - vj, g.normal)) *
                   g.normal;
        }
        force_i += force;
        p.fx[j] -= force.x;
        p.fy[j] -= force.y;
        p.fz[j] -= force.z;
        if constexpr (Friction::enabled) {
          torque_i += r.torque_on_i;
          p.tx[j] += r.torque_on_j.x;
          p.ty[j] += r.torque_on_j.y;
          p.tz[j] += r.torque_on_j.z;
        }
      }

      const std::size_t slots = i * p.walls_per_particle;
      for (std::int32_t k = list.wall_offsets[i]; k < list.wall_offsets[i + 1]; ++k) {
        const std::size_t w = list.walls[k];
        Vec3& spring = p.wall_spring[slots + w];
        const WallContactPoint c = walls.closest(w, xi, yi, zi);
        const bool touching = c.distance_m < ri;
        if constexpr (Friction::enabled) {
          if (!touching) spring = Vec3{};
        }
        if constexpr (Cohesion::enabled) {
          if (c.distance_m > ri && !p.wall_bridge[slots + w]) continue;
        } else {
          if (!touching) continue;
        }
        if (touching) {
          ContactGeometry g;
          g.normal = c.normal;
          g.overlap_m = ri - c.distance_m;
          g.lever_i_m = ri;
          g.lever_j_m = 0;
          g.effective_radius_m = ri;
          g.effective_mass_kg = mi;
          monitor.observe(g.overlap_m, p.id[i]);
          const ContactResult r =
              evaluate_contact(g, ContactMotion{vi, {}, wi, {}}, particle_wall_, dt, spring);
          force_i += r.force_on_i;
          if constexpr (Friction::enabled) torque_i += r.torque_on_i;
        }
        if constexpr (Cohesion::enabled) {
          const double gap = c.distance_m - ri;
          std::uint8_t& bridge = p.wall_bridge[slots + w];
          if (gap > cohesion_particle_wall_.bridge.rupture_distance_m || c.back_face) {
            bridge = 0;
          } else {
            bridge = 1;
            force_i += Cohesion::normal_force_n(cohesion_particle_wall_, gap, ri, ri,
                                                dot(vi, c.normal)) *
                       c.normal;
          }
        }
      }

      p.fx[i] += force_i.x;
      p.fy[i] += force_i.y;
      p.fz[i] += force_i.z;
      if constexpr (Friction::enabled) {
        p.tx[i] += torque_i.x;
        p.ty[i] += torque_i.y;
        p.tz[i] += torque_i.z;
      }
    }
    if constexpr (Cohesion::enabled) compute_stretched_bridges(p, list, periodic_length_y_m);
  }

 private:
  // The second pass of a wet scene: the bridges whose surfaces do not touch. Kept out of the
  // contact loop, whose register pressure it would raise (and whose live values the
  // exponential's libm call would spill), so that the contacts cost what they cost dry.
  void compute_stretched_bridges(ParticleStore& p, NeighborList& list,
                                 double periodic_length_y_m) const {
    const double rupture_m = cohesion_particle_particle_.bridge.rupture_distance_m;
    for (const StretchedBridge& b : stretched_bridges_) {
      const auto i = static_cast<std::size_t>(b.particle);
      const std::int32_t j = list.neighbors[b.entry];
      const double dx = p.x[i] - p.x[j];
      const double dy = p.y[i] - p.y[j] + list.image[b.entry] * periodic_length_y_m;
      const double dz = p.z[i] - p.z[j];
      const double distance = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double ri = p.radius[i], rj = p.radius[j];
      const double contact_distance = ri + rj;
      const double gap = distance - contact_distance;
      if (gap > rupture_m) {
        list.bridge[b.entry] = 0;
        continue;
      }
      list.bridge[b.entry] = 1;
      const double inv_distance = 1 / distance;
      const Vec3 normal{dx * inv_distance, dy * inv_distance, dz * inv_distance};
      const double effective_radius = ri * rj / contact_distance;
      const double normal_speed = (p.vx[i] - p.vx[j]) * normal.x + (p.vy[i] - p.vy[j]) * normal.y +
                                  (p.vz[i] - p.vz[j]) * normal.z;
      const Vec3 force = Cohesion::normal_force_n(cohesion_particle_particle_, gap,
                                                  2 * effective_radius, effective_radius,
                                                  normal_speed) *
                         normal;
      p.fx[i] += force.x;
      p.fy[i] += force.y;
      p.fz[i] += force.z;
      p.fx[j] -= force.x;
      p.fy[j] -= force.y;
      p.fz[j] -= force.z;
    }
  }

  struct StretchedBridge {
    std::int32_t particle;  // i
    std::int32_t entry;     // its pair's index in the neighbour list
  };
  // Scratch of compute(), refilled every step; its capacity is kept, so no step allocates once
  // the bed's bridge count has been reached.
  mutable std::vector<StretchedBridge> stretched_bridges_;

  Params particle_particle_;
  Params particle_wall_;
  [[no_unique_address]] CohesionParams cohesion_particle_particle_;
  [[no_unique_address]] CohesionParams cohesion_particle_wall_;
};

}  // namespace dem
