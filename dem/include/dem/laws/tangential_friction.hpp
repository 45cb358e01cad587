// Tangential spring-dashpot capped by Coulomb friction (SPEC.md section 1; Cundall and Strack
// 1979, with the history handling of LAMMPS' granular pair styles).
//
//   xi  += v_t dt                        accumulated tangential displacement, m
//   F_t  = -k_t xi - c_t v_t             N
//   |F_t| <= mu |F_n|: when exceeded, F_t is scaled onto the cone and xi is reset to the spring
//   length that gives it, so the contact slides and does not store extra energy.
// Before each step xi is rotated into the current tangent plane (its length kept) so that a
// rolling pair does not build spurious normal components.
#pragma once

#include "dem/vec3.hpp"

namespace dem {

// The tangential models, chosen at compile time. A frictionless scene (mu = 0 for pairs and
// walls, no rolling resistance) compiles Frictionless: no tangential force, no spring history,
// no torque; its spins never change, so the integrator does not advance them either.
struct CoulombFriction {
  static constexpr bool enabled = true;
};
struct Frictionless {
  static constexpr bool enabled = false;
};

inline Vec3 tangential_friction_force(Vec3& displacement_m, const Vec3& normal,
                                      const Vec3& tangential_velocity_m_s, double time_step_s,
                                      double stiffness_n_m, double damping_n_s_m,
                                      double friction_coefficient, double normal_force_n) {
  const double length_before = dot(displacement_m, displacement_m);
  displacement_m -= dot(displacement_m, normal) * normal;
  const double length_after = dot(displacement_m, displacement_m);
  if (length_after > 0) displacement_m *= std::sqrt(length_before / length_after);
  displacement_m += tangential_velocity_m_s * time_step_s;

  Vec3 force = -stiffness_n_m * displacement_m - damping_n_s_m * tangential_velocity_m_s;
  const double limit = friction_coefficient * (normal_force_n > 0 ? normal_force_n : 0);
  const double magnitude_squared = dot(force, force);
  if (magnitude_squared > limit * limit) {
    force *= limit / std::sqrt(magnitude_squared);
    displacement_m = (-1.0 / stiffness_n_m) * (force + damping_n_s_m * tangential_velocity_m_s);
  }
  return force;
}

}  // namespace dem
