// Linear spring-dashpot contact (docs/physics.md, Contact; Cundall and Strack 1979).
//
//   F_n = k_n delta,  k_t = (2/7) k_n                 N, N/m
//   c_n = 2 zeta sqrt(m* k_n),  c_t = 2 zeta sqrt(m* k_t)   N s/m
// with zeta = -ln e / sqrt(ln^2 e + pi^2): the rebound of a head-on impact has restitution e
// exactly (contact ending when the overlap returns to zero).
#pragma once

#include <cmath>

#include "dem/laws/contact_stiffness.hpp"
#include "dem/laws/damping.hpp"

namespace dem {

struct LinearSpringDashpot {
  static constexpr bool has_history = false;  // the force depends on the overlap alone

  struct Params {
    double normal_stiffness_n_m = 0;
    double tangential_stiffness_n_m = 0;
    double damping_ratio = 0;

    static Params from_material(double normal_stiffness_n_m, double restitution) {
      return {normal_stiffness_n_m, (2.0 / 7.0) * normal_stiffness_n_m,
              damping_ratio_from_restitution(restitution)};
    }
  };

  static ContactStiffness evaluate(const Params& p, double overlap_m, double /*effective_radius_m*/,
                                   double effective_mass_kg) {
    // c_t = c_n sqrt(k_t / k_n) = c_n sqrt(2/7).
    const double normal_damping =
        2 * p.damping_ratio * std::sqrt(p.normal_stiffness_n_m * effective_mass_kg);
    return {p.normal_stiffness_n_m * overlap_m, normal_damping, p.tangential_stiffness_n_m,
            std::sqrt(2.0 / 7.0) * normal_damping};
  }
};

}  // namespace dem
