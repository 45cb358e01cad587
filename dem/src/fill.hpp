// Deterministic, overlap-free placement of the particles in the hopper before they settle
// (docs/physics.md, Hopper, fill and discharge "Fill"): a jittered lattice from the closed gate up,
// odd layers shifted by half a spacing, filled from the bottom. In a wedge the lattice fills the
// wedge too, so no particle falls far onto an incline: a fall from the top of a steep wedge (0.14 m
// at 20 deg in the study bin) hit the walls at ~1.7 m/s and overlapped beyond the health limit
// (docs/physics.md).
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
  // One horizontal layer of sites: `columns` sites in x from x_first_m, each repeated over the
  // rows in y.
  struct Layer {
    double z_m;
    double x_first_m;
    std::int64_t columns;
  };
  Layer layer(std::int64_t index) const;

  Scene scene_;
  double spacing_m_;
  double jitter_m_;
  double margin_m_;
  double tan_angle_, cos_angle_;  // of the inclines' half-angle theta
  std::int64_t layers_;
  std::int64_t rows_y_;
  double y_start_m_, y_spacing_m_;
  std::int64_t capacity_ = 0;
};

}  // namespace dem
