// The scene of the checkpoint fuzz target and of its seeds: 40 wet particles with a squeeze film
// in a small flat hopper, so that a state holds pair and wall springs and liquid bridges.
#pragma once

#include <cstdio>
#include <cstdlib>

#include "dem/scene.hpp"

namespace fuzz {

inline dem::Scene checkpoint_scene() {
  const dem::RawScene keys = {
      {"particles.count", "40"},
      {"particles.diameter_m", "0.002"},
      {"particles.density_kg_m3", "2500"},
      {"material.youngs_modulus_pa", "5e7"},
      {"hopper.bin_width_m", "0.016"},
      {"hopper.bin_height_m", "0.03"},
      {"hopper.outlet_width_m", "0.008"},
      {"hopper.half_angle_deg", "90"},
      {"hopper.thickness_m", "0.005"},
      {"liquid.bond_number", "3"},
      {"liquid.content", "0.01"},
      {"liquid.viscosity_pa_s", "0.001"},
      {"output.sample_interval_s", "0.002"},
  };
  const dem::SceneParseResult parsed = dem::parse_scene(keys);
  if (!parsed.scene) {
    for (const dem::FieldError& e : parsed.errors) {
      std::fprintf(stderr, "checkpoint_scene: %s: %s\n", e.key.c_str(), e.message.c_str());
    }
    std::abort();
  }
  return *parsed.scene;
}

}  // namespace fuzz
