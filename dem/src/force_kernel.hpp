// The pair and wall loops, written once and instantiated per combination of laws: the inner loop
// carries no branch on the physics model and no virtual call.
#pragma once

#include <cstdint>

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
                       double length_y, OverlapMonitor& monitor) const = 0;
};

template <class Law, class Rolling>
class ContactForceKernel final : public ForceKernel {
 public:
  using Params = ContactParams<Law, Rolling>;
  ContactForceKernel(Params particle_particle, Params particle_wall)
      : particle_particle_(particle_particle), particle_wall_(particle_wall) {}

  void compute(ParticleStore& p, NeighborList& list, const Walls& walls, double dt,
               double length_y, OverlapMonitor& monitor) const override {
    const std::size_t n = p.size();
    std::fill(p.fx.begin(), p.fx.end(), 0.0);
    std::fill(p.fy.begin(), p.fy.end(), 0.0);
    std::fill(p.fz.begin(), p.fz.end(), 0.0);
    std::fill(p.tx.begin(), p.tx.end(), 0.0);
    std::fill(p.ty.begin(), p.ty.end(), 0.0);
    std::fill(p.tz.begin(), p.tz.end(), 0.0);

    for (std::size_t i = 0; i < n; ++i) {
      const double xi = p.x[i], yi = p.y[i], zi = p.z[i], ri = p.radius[i], mi = p.mass[i];
      const Vec3 vi{p.vx[i], p.vy[i], p.vz[i]};
      const Vec3 wi{p.wx[i], p.wy[i], p.wz[i]};
      Vec3 force_i{}, torque_i{};
      for (std::int32_t k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
        const std::int32_t j = list.neighbors[k];
        const double dx = xi - p.x[j];
        const double dy = yi - p.y[j] + list.image[k] * length_y;
        const double dz = zi - p.z[j];
        const double distance2 = dx * dx + dy * dy + dz * dz;
        const double rj = p.radius[j];
        const double contact_distance = ri + rj;
        if (distance2 >= contact_distance * contact_distance) {
          list.spring[k] = Vec3{};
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
        const ContactMotion motion{vi, {p.vx[j], p.vy[j], p.vz[j]}, wi, {p.wx[j], p.wy[j], p.wz[j]}};
        const ContactResult r =
            evaluate_contact<Law, Rolling>(g, motion, particle_particle_, dt, list.spring[k]);
        force_i += r.force_on_i;
        torque_i += r.torque_on_i;
        p.fx[j] -= r.force_on_i.x;
        p.fy[j] -= r.force_on_i.y;
        p.fz[j] -= r.force_on_i.z;
        p.tx[j] += r.torque_on_j.x;
        p.ty[j] += r.torque_on_j.y;
        p.tz[j] += r.torque_on_j.z;
      }

      for (std::int32_t k = list.wall_offsets[i]; k < list.wall_offsets[i + 1]; ++k) {
        const std::size_t w = list.walls[k];
        Vec3& spring = p.wall_spring[i * p.walls_per_particle + w];
        const WallContactPoint c = walls.closest(w, xi, yi, zi);
        if (c.distance_m >= ri) {
          spring = Vec3{};
          continue;
        }
        ContactGeometry g;
        g.normal = c.normal;
        g.overlap_m = ri - c.distance_m;
        g.lever_i_m = ri;
        g.lever_j_m = 0;
        g.effective_radius_m = ri;
        g.effective_mass_kg = mi;
        monitor.observe(g.overlap_m, p.id[i]);
        const ContactMotion motion{vi, {}, wi, {}};
        const ContactResult r =
            evaluate_contact<Law, Rolling>(g, motion, particle_wall_, dt, spring);
        force_i += r.force_on_i;
        torque_i += r.torque_on_i;
      }

      p.fx[i] += force_i.x;
      p.fy[i] += force_i.y;
      p.fz[i] += force_i.z;
      p.tx[i] += torque_i.x;
      p.ty[i] += torque_i.y;
      p.tz[i] += torque_i.z;
    }
  }

 private:
  Params particle_particle_;
  Params particle_wall_;
};

}  // namespace dem
