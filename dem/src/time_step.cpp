#include "time_step.hpp"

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
  return std::numbers::pi * std::sqrt(0.5 * smallest_mass_kg / scene.material.normal_stiffness_n_m);
}

}  // namespace dem
