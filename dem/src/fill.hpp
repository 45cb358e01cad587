// Deterministic, overlap-free placement of the particles in the bin before they settle
// (SPEC.md section 3 "Fill"): a jittered lattice above the inclined walls, odd layers shifted by
// half a spacing, filled from the bottom.
#pragma once

#include <cstdint>
#include <vector>

#include "dem/scene.hpp"
#include "dem/vec3.hpp"

namespace dem {

struct PlacedParticle {
  Vec3 position_m;
  double radius_m;
};

class FillLattice {
 public:
  explicit FillLattice(const Scene& scene);

  std::int64_t capacity() const;
  // The scene's particles.count particles; requires count <= capacity().
  std::vector<PlacedParticle> place() const;
  // Height of the highest lattice layer in use, m.
  double top_height_m(std::int64_t count) const;

 private:
  Scene scene_;
  double spacing_m_;
  double jitter_m_;
  double x_start_m_;
  double z_start_m_;
  std::int64_t columns_even_, columns_odd_, rows_y_, layers_;
  double y_start_m_, y_spacing_m_;
};

}  // namespace dem
