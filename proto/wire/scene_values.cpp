#include "wire/scene_values.hpp"

namespace wire {

hopper::v1::SceneValues scene_values(const dem::Scene& scene) {
  hopper::v1::SceneValues values;
  values.set_bond_number(scene.liquid.wet ? scene.liquid.bond_number : 0.0);
  values.set_liquid_content(scene.liquid.wet ? scene.liquid.content : 0.0);
  values.set_outlet_width_m(scene.hopper.outlet_width_m);
  values.set_half_angle_deg(scene.hopper.half_angle_deg);
  values.set_particle_diameter_m(scene.particles.diameter_m);
  values.set_slot_thickness_m(scene.hopper.thickness_m);
  values.set_gravity_m_s2(scene.gravity_m_s2);
  values.set_seed(scene.seed);
  return values;
}

}  // namespace wire
