#include "time_step.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dem {

double reference_time_s(const Scene& scene) {
  const double smallest_radius_m =
      0.5 * scene.particles.diameter_m * (1 - scene.particles.diameter_spread);
  const double rho = scene.particles.density_kg_m3;
  if (scene.material.contact_model == ContactModel::hertz_mindlin) {
    const double nu = scene.material.poisson_ratio;
    const double shear_modulus_pa = scene.material.youngs_modulus_pa / (2 * (1 + nu));
    return std::numbers::pi * smallest_radius_m * std::sqrt(rho / shear_modulus_pa) /
           (0.1631 * nu + 0.8766);
  }
  const double smallest_mass_kg =
      rho * 4.0 / 3.0 * std::numbers::pi * std::pow(smallest_radius_m, 3);
  double stiffest_n_m = scene.material.normal_stiffness_n_m;
  if (scene.material.contact_model == ContactModel::walton_braun) {
    // Unloading runs on k2 = k1/e^2, stiffest for the smaller restitution.
    const double e = std::min(scene.material.particle_particle.restitution,
                              scene.material.particle_wall.restitution);
    stiffest_n_m /= e * e;
  }
  return std::numbers::pi * std::sqrt(0.5 * smallest_mass_kg / stiffest_n_m);
}

}  // namespace dem
