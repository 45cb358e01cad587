// Shared pieces of the DEM verification tests: the reference material, the classical analytic
// results they are compared with, and small helpers to build and observe a ParticleSystem.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <numbers>
#include <string>

#include "dem/scene.hpp"
#include "dem/system.hpp"
#include "dem/vec3.hpp"

namespace verification {

// Glass-like beads with a softened modulus (docs/physics.md, Contact): d = 2 mm, rho = 2500 kg/m^3,
// E = 100 MPa, nu = 0.3; a linear spring of 1e4 N/m gives overlaps of the same order (~1% of d
// at 0.6 m/s).
inline constexpr double kDiameter = 2e-3;           // m
inline constexpr double kRadius = 0.5 * kDiameter;  // m
inline constexpr double kDensity = 2500;            // kg/m^3
inline constexpr double kYoungsModulus = 1e8;       // Pa
inline constexpr double kPoissonRatio = 0.3;        // -
inline constexpr double kLinearStiffness = 1e4;     // N/m
inline constexpr double kGravity = 9.81;            // m/s^2

inline double sphere_mass(double radius_m, double density_kg_m3 = kDensity) {
  return density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * radius_m * radius_m * radius_m;
}

inline double shear_modulus(double youngs_modulus_pa = kYoungsModulus,
                            double poisson_ratio = kPoissonRatio) {
  return youngs_modulus_pa / (2 * (1 + poisson_ratio));
}

// Identical materials (and walls of the particles' material): 1/E* = 2(1 - nu^2)/E,
// 1/G* = 2(2 - nu)/G.
inline double effective_youngs_modulus(double youngs_modulus_pa = kYoungsModulus,
                                       double poisson_ratio = kPoissonRatio) {
  return youngs_modulus_pa / (2 * (1 - poisson_ratio * poisson_ratio));
}
inline double effective_shear_modulus(double youngs_modulus_pa = kYoungsModulus,
                                      double poisson_ratio = kPoissonRatio) {
  return shear_modulus(youngs_modulus_pa, poisson_ratio) / (2 * (2 - poisson_ratio));
}

// Rayleigh time t_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766), s.
inline double rayleigh_time(double radius_m = kRadius, double density_kg_m3 = kDensity,
                            double youngs_modulus_pa = kYoungsModulus,
                            double poisson_ratio = kPoissonRatio) {
  return std::numbers::pi * radius_m *
         std::sqrt(density_kg_m3 / shear_modulus(youngs_modulus_pa, poisson_ratio)) /
         (0.1631 * poisson_ratio + 0.8766);
}

// Damping ratio of a linear oscillator with restitution e: zeta = -ln e / sqrt(ln^2 e + pi^2).
inline double damping_ratio(double restitution) {
  const double log_e = std::log(restitution);
  return -log_e / std::sqrt(log_e * log_e + std::numbers::pi * std::numbers::pi);
}

// Duration of a linear spring-dashpot contact: pi / (omega_0 sqrt(1 - zeta^2)), s.
inline double linear_contact_time(double stiffness_n_m, double effective_mass_kg,
                                  double restitution) {
  const double zeta = damping_ratio(restitution);
  return std::numbers::pi * std::sqrt(effective_mass_kg / stiffness_n_m) /
         std::sqrt(1 - zeta * zeta);
}

// Duration of a Walton-Braun contact: a quarter period on the loading stiffness k1 and one on the
// unloading k2 = k1/e^2, (pi/2) sqrt(m*/k1) (1 + e), s (dem/include/dem/laws/walton_braun.hpp).
inline double walton_braun_contact_time(double loading_stiffness_n_m, double effective_mass_kg,
                                        double restitution) {
  return 0.5 * std::numbers::pi * std::sqrt(effective_mass_kg / loading_stiffness_n_m) *
         (1 + restitution);
}

// Classical elastic Hertz impact at relative approach speed v (Johnson, Contact Mechanics, 11.1):
//   (1/2) m* v^2 = (8/15) E* sqrt(R*) delta_max^(5/2)
//   delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)
//   F_max = (4/3) E* sqrt(R*) delta_max^(3/2)
//   t_c = 2 (delta_max / v) int_0^1 du / sqrt(1 - u^(5/2)) = 2.9432 delta_max / v
struct HertzImpact {
  double max_overlap_m;
  double peak_force_n;
  double contact_time_s;
};

// 2 int_0^1 du / sqrt(1 - u^(5/2)) = (2 sqrt(pi)/(5/2)) Gamma(2/5) / Gamma(9/10).
inline double hertz_contact_time_constant() {
  return 2 * std::sqrt(std::numbers::pi) * std::tgamma(0.4) / (2.5 * std::tgamma(0.9));
}

inline HertzImpact hertz_impact(double effective_mass_kg, double effective_radius_m,
                                double effective_modulus_pa, double approach_speed_m_s) {
  HertzImpact h;
  h.max_overlap_m = std::pow(15 * effective_mass_kg * approach_speed_m_s * approach_speed_m_s /
                                 (16 * effective_modulus_pa * std::sqrt(effective_radius_m)),
                             0.4);
  h.peak_force_n = 4.0 / 3.0 * effective_modulus_pa * std::sqrt(effective_radius_m) *
                   std::pow(h.max_overlap_m, 1.5);
  h.contact_time_s = hertz_contact_time_constant() * h.max_overlap_m / approach_speed_m_s;
  return h;
}

// A configuration with the reference material, no walls and no gravity, whose domain is the
// box given (a cell grid only: it must contain the particles with room to spare).
inline dem::SystemConfig base_config(dem::ContactModel model, double time_step_s,
                                     const dem::Box& domain) {
  dem::SystemConfig c;
  c.contact_model = model;
  c.youngs_modulus_pa = kYoungsModulus;
  c.poisson_ratio = kPoissonRatio;
  c.normal_stiffness_n_m = kLinearStiffness;
  c.particle_particle = {1.0, 0.0, 0.0};
  c.particle_wall = {1.0, 0.0, 0.0};
  c.gravity_m_s2 = 0;
  c.time_step_s = time_step_s;
  c.neighbor_skin_m = 0.1 * kDiameter;
  c.domain = domain;
  c.max_overlap_fraction = 0.5;  // the tests judge overlaps themselves
  return c;
}

// A horizontal floor z = 0 (normal +z), long enough for everything the tests do on it.
inline dem::SegmentWall floor_wall(double half_length_m = 0.1) {
  return {-half_length_m, 0, half_length_m, 0};
}

inline bool is_zero(const dem::Vec3& v) {
  return v.x == 0 && v.y == 0 && v.z == 0;
}

// True when some particle felt a contact force at the last force evaluation (evaluated at the
// current positions: no overlap anywhere means all the energy is kinetic).
inline bool any_contact(const dem::ParticleSystem& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!is_zero(s.particle(i).force_n)) return true;
  }
  return false;
}

inline dem::Vec3 total_momentum(const dem::ParticleSystem& s) {
  dem::Vec3 p{};
  for (std::size_t i = 0; i < s.size(); ++i) {
    const dem::ParticleState q = s.particle(i);
    p += q.mass_kg * q.velocity_m_s;
  }
  return p;
}

// A contact model's name in test names: Hertz, Linear, WaltonBraun.
inline std::string contact_model_name(dem::ContactModel model) {
  switch (model) {
    case dem::ContactModel::hertz_mindlin:
      return "Hertz";
    case dem::ContactModel::linear_spring_dashpot:
      return "Linear";
    case dem::ContactModel::walton_braun:
      return "WaltonBraun";
  }
  return "Unknown";
}

// Names the instances of a test parameterised on the contact model.
inline std::string contact_model_test_name(
    const ::testing::TestParamInfo<dem::ContactModel>& info) {
  return contact_model_name(info.param);
}

inline double relative_error(double measured, double expected) {
  return std::abs(measured - expected) / std::abs(expected);
}

}  // namespace verification
