// Structure-of-arrays particle storage: each quantity contiguous, so the integrator streams
// through memory and the pair loop touches only what it reads.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "dem/vec3.hpp"

namespace dem {

struct ParticleStore {
  std::vector<double> x, y, z;      // position, m
  std::vector<double> vx, vy, vz;   // velocity, m/s
  std::vector<double> wx, wy, wz;   // angular velocity, rad/s
  std::vector<double> fx, fy, fz;   // contact force, N
  std::vector<double> tx, ty, tz;   // contact torque, N m
  std::vector<double> radius;       // m
  std::vector<double> mass;         // kg
  std::vector<double> inv_mass;     // 1/kg
  std::vector<double> inv_inertia;  // 1/(kg m^2), sphere I = m d^2 / 10
  std::vector<std::int64_t> id;
  // Positions when the neighbour list was last built, m.
  std::vector<double> x_built, y_built, z_built;
  // Tangential spring of each particle against each wall, m (walls_per_particle slots each).
  std::vector<Vec3> wall_spring;
  // Whether a liquid bridge joins the particle to each wall (same slots as wall_spring).
  std::vector<std::uint8_t> wall_bridge;
  // The largest overlap of each particle-wall contact so far, m (same slots), kept only for a
  // contact law with history (keeps_wall_max_overlap): empty otherwise.
  std::vector<double> wall_max_overlap;
  std::size_t walls_per_particle = 0;
  bool keeps_wall_max_overlap = false;

  std::size_t size() const { return x.size(); }

  static constexpr std::size_t kColumns = 22;  // the double columns above
  std::array<std::vector<double>*, kColumns> columns() {
    return {&x,    &y,        &z,           &vx,      &vy,      &vz,     &wx, &wy,
            &wz,   &fx,       &fy,          &fz,      &tx,      &ty,     &tz, &radius,
            &mass, &inv_mass, &inv_inertia, &x_built, &y_built, &z_built};
  }

  void push(const Vec3& position, const Vec3& velocity, const Vec3& spin, double r, double m,
            std::int64_t particle_id) {
    x.push_back(position.x), y.push_back(position.y), z.push_back(position.z);
    vx.push_back(velocity.x), vy.push_back(velocity.y), vz.push_back(velocity.z);
    wx.push_back(spin.x), wy.push_back(spin.y), wz.push_back(spin.z);
    fx.push_back(0), fy.push_back(0), fz.push_back(0);
    tx.push_back(0), ty.push_back(0), tz.push_back(0);
    radius.push_back(r);
    mass.push_back(m);
    inv_mass.push_back(1 / m);
    inv_inertia.push_back(1 / (0.4 * m * r * r));
    id.push_back(particle_id);
    x_built.push_back(position.x), y_built.push_back(position.y), z_built.push_back(position.z);
    wall_spring.resize(wall_spring.size() + walls_per_particle);
    wall_bridge.resize(wall_bridge.size() + walls_per_particle);
    if (keeps_wall_max_overlap)
      wall_max_overlap.resize(wall_max_overlap.size() + walls_per_particle);
  }

  // Renumbers the particles: new particle k is old particle order[k]; particles not in `order`
  // are dropped. old_to_new[i] is the new index of old particle i, or -1. The scratch buffers keep
  // their capacity, so a renumbering allocates nothing once the first one is done; `threads`
  // threads move the columns.
  void permute(const std::vector<std::int32_t>& order, std::vector<std::int32_t>& old_to_new,
               int threads = 1) {
    const std::size_t n = size(), kept = order.size();
    old_to_new.assign(n, -1);
    for (std::size_t k = 0; k < kept; ++k) old_to_new[order[k]] = static_cast<std::int32_t>(k);
    std::array<std::vector<double>*, kColumns> all = columns();
#pragma omp parallel for num_threads(threads) if (threads > 1) schedule(static)
    for (std::size_t c = 0; c < all.size(); ++c) {
      std::vector<double>& column = *all[c];
      std::vector<double>& scratch = scratch_[c];
      scratch.resize(kept);
      for (std::size_t k = 0; k < kept; ++k) scratch[k] = column[order[k]];
      column.swap(scratch);
    }
    scratch_ids_.resize(kept);
    for (std::size_t k = 0; k < kept; ++k) scratch_ids_[k] = id[order[k]];
    id.swap(scratch_ids_);
    const std::size_t stride = walls_per_particle;
    scratch_springs_.resize(kept * stride);
    scratch_bridges_.resize(kept * stride);
    for (std::size_t k = 0; k < kept; ++k) {
      for (std::size_t w = 0; w < stride; ++w) {
        scratch_springs_[k * stride + w] = wall_spring[order[k] * stride + w];
        scratch_bridges_[k * stride + w] = wall_bridge[order[k] * stride + w];
      }
    }
    wall_spring.swap(scratch_springs_);
    wall_bridge.swap(scratch_bridges_);
    if (keeps_wall_max_overlap) {
      scratch_overlaps_.resize(kept * stride);
      for (std::size_t k = 0; k < kept; ++k) {
        for (std::size_t w = 0; w < stride; ++w) {
          scratch_overlaps_[k * stride + w] = wall_max_overlap[order[k] * stride + w];
        }
      }
      wall_max_overlap.swap(scratch_overlaps_);
    }
  }

 private:
  std::array<std::vector<double>, kColumns>
      scratch_;  // one per column, so columns move in parallel
  std::vector<std::int64_t> scratch_ids_;
  std::vector<Vec3> scratch_springs_;
  std::vector<std::uint8_t> scratch_bridges_;
  std::vector<double> scratch_overlaps_;
};

}  // namespace dem
