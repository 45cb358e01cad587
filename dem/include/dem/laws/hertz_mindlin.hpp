// Hertz-Mindlin contact with restitution-based dashpots (docs/physics.md, Contact; Tsuji et al.
// 1992, the damping calibration of the EDEM manual).
//
//   F_n = (4/3) E* sqrt(R*) delta^(3/2)                         N
//   S_n = 2 E* sqrt(R* delta),  S_t = 8 G* sqrt(R* delta)       N/m
//   c_n = 2 sqrt(5/6) zeta sqrt(S_n m*),  c_t = 2 sqrt(5/6) zeta sqrt(S_t m*)   N s/m
// with zeta = -ln e / sqrt(ln^2 e + pi^2) (the beta of the usual statement is -zeta), so the
// dashpot force -c_n v_n opposes the normal relative velocity. With this calibration the rebound of
// a head-on impact has restitution e independent of the impact speed. Particles and walls share E
// and nu: 1/E* = 2(1 - nu^2)/E, 1/G* = 2(2 - nu)/G, G = E/(2(1 + nu)).
#pragma once

#include <cmath>

#include "dem/laws/contact_stiffness.hpp"
#include "dem/laws/damping.hpp"

namespace dem {

struct HertzMindlin {
  static constexpr bool has_history = false;  // the force depends on the overlap alone

  struct Params {
    double effective_youngs_modulus_pa = 0;
    double effective_shear_modulus_pa = 0;
    double damping_factor = 0;  // 2 sqrt(5/6) zeta, dimensionless
    // c_t / c_n = sqrt(S_t / S_n) = sqrt(4 G* / E*): one square root per contact saved.
    double tangential_damping_ratio = 0;

    static Params from_material(double youngs_modulus_pa, double poisson_ratio,
                                double restitution) {
      const double shear_modulus_pa = youngs_modulus_pa / (2 * (1 + poisson_ratio));
      const double effective_youngs = youngs_modulus_pa / (2 * (1 - poisson_ratio * poisson_ratio));
      const double effective_shear = shear_modulus_pa / (2 * (2 - poisson_ratio));
      return {effective_youngs, effective_shear,
              2 * std::sqrt(5.0 / 6.0) * damping_ratio_from_restitution(restitution),
              std::sqrt(4 * effective_shear / effective_youngs)};
    }
  };

  static ContactStiffness evaluate(const Params& p, double overlap_m, double effective_radius_m,
                                   double effective_mass_kg) {
    const double contact_radius_m = std::sqrt(effective_radius_m * overlap_m);
    const double normal_stiffness = 2 * p.effective_youngs_modulus_pa * contact_radius_m;
    const double normal_damping =
        p.damping_factor * std::sqrt(normal_stiffness * effective_mass_kg);
    return {(2.0 / 3.0) * normal_stiffness * overlap_m, normal_damping,
            8 * p.effective_shear_modulus_pa * contact_radius_m,
            p.tangential_damping_ratio * normal_damping};
  }
};

}  // namespace dem
