// Tangential spring-dashpot capped by Coulomb friction (docs/physics.md, Contact; Cundall and
// Strack 1979, with the history handling of LAMMPS' granular pair styles).
//
//   xi  += v_t dt                        accumulated tangential displacement, m
//   F_t  = -k_t xi - c_t v_t             N
//   |F_t| <= mu |F_n|: when exceeded, F_t is scaled onto the cone and xi is reset to the spring
//   length that gives it, so the contact slides and does not store extra energy.
// Before each step xi is rotated into the current tangent plane (its length kept) so that a
// rolling pair does not build spurious normal components.
#pragma once

#include <algorithm>
#include <limits>

#include "dem/vec3.hpp"

namespace dem {

inline constexpr double kSmallestNormal = std::numeric_limits<double>::min();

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
  // Without a branch (see below): a projection of length 0 is 0 whatever it is scaled by.
  displacement_m *= std::sqrt(length_before / std::max(length_after, kSmallestNormal));
  displacement_m += tangential_velocity_m_s * time_step_s;

  const Vec3 trial = -stiffness_n_m * displacement_m - damping_n_s_m * tangential_velocity_m_s;
  const double limit = friction_coefficient * (normal_force_n > 0 ? normal_force_n : 0);
  // Both outcomes are computed and one is selected, without a branch: whether a contact slides
  // is as good as random to the branch predictor, and it is known only at the end of the
  // contact's long chain of square roots, so a mispredicted branch here would discard the next
  // contact's work too. A sticking contact's force and spring are unchanged to the bit (x 1.0).
  const double magnitude = std::sqrt(dot(trial, trial));
  const bool sliding = magnitude > limit;
  const double scale = std::min(limit / std::max(magnitude, kSmallestNormal), 1.0);
  const Vec3 force = scale * trial;
  const Vec3 sliding_displacement =
      (-1.0 / stiffness_n_m) * (force + damping_n_s_m * tangential_velocity_m_s);
  displacement_m.x = sliding ? sliding_displacement.x : displacement_m.x;
  displacement_m.y = sliding ? sliding_displacement.y : displacement_m.y;
  displacement_m.z = sliding ? sliding_displacement.z : displacement_m.z;
  return force;
}

}  // namespace dem
