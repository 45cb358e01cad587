// The smallest valid scene of the unit tests: only the keys without a default, plus the Young's
// modulus that Hertz-Mindlin needs (100 particles of 2 mm, a 60 degree hopper, periodic 2.5 d).
#pragma once

#include "dem/scene.hpp"

namespace hopper_test {

inline dem::RawScene minimal_scene_keys() {
  return {
      {"particles.count", "100"},          {"particles.diameter_m", "0.002"},
      {"particles.density_kg_m3", "2500"}, {"material.youngs_modulus_pa", "5e7"},
      {"hopper.bin_width_m", "0.04"},      {"hopper.bin_height_m", "0.08"},
      {"hopper.outlet_width_m", "0.01"},   {"hopper.half_angle_deg", "60"},
      {"hopper.thickness_m", "0.005"},
  };
}

}  // namespace hopper_test
