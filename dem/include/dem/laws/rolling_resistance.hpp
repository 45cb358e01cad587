// Rolling resistance models (docs/physics.md, Contact, "optional rolling friction (constant torque
// model)"). Chosen at compile time: a scene without rolling friction compiles the empty model.
//
// ConstantTorqueRolling (Ai et al., Powder Technol. 206, 2011, model A):
//   M_r = -mu_r R* |F_n| w_hat,  w = tangential part of (omega_i - omega_j)     N m
// A directional constant torque: it stops rolling but can chatter about zero relative rotation;
// below a relative rolling speed of 1e-12 rad/s it is switched off.
#pragma once

#include "dem/vec3.hpp"

namespace dem {

struct NoRollingResistance {
  struct Params {};
  static constexpr bool enabled = false;
  static Vec3 torque_on_i(const Params&, const Vec3&, const Vec3&, double, double) { return {}; }
};

struct ConstantTorqueRolling {
  struct Params {
    double coefficient = 0;  // mu_r, dimensionless
  };
  static constexpr bool enabled = true;

  static Vec3 torque_on_i(const Params& p, const Vec3& normal, const Vec3& relative_spin_rad_s,
                          double effective_radius_m, double normal_force_n) {
    Vec3 rolling = relative_spin_rad_s - dot(relative_spin_rad_s, normal) * normal;
    const double speed = norm(rolling);
    if (speed < 1e-12 || normal_force_n <= 0) return {};
    return (-p.coefficient * effective_radius_m * normal_force_n / speed) * rolling;
  }
};

}  // namespace dem
