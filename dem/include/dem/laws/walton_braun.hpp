// Walton and Braun's hysteretic linear contact, the published study's (docs/physics.md, Contact;
// O. R. Walton and R. L. Braun, J. Rheol. 30, 949-980, 1986, their normal force model):
//
//   loading                    F_n = k1 delta                                 N
//   unloading and reloading    F_n = k2 (delta - delta_0),  delta_0 = delta_max (1 - k1/k2)
//   F_n = max(0, min(k1 delta, k2 (delta - delta_0)))     back on the loading line past delta_max
// with k1 the loading stiffness (material.normal_stiffness_n_m) and k2 = k1 / e^2 the unloading
// one: a head-on impact rebounds with restitution e = sqrt(k1/k2) at any speed, and lasts
// (pi/2) (sqrt(m*/k1) + sqrt(m*/k2)) = (pi/2) sqrt(m*/k1) (1 + e). No dashpot: the hysteresis
// alone dissipates. delta_max, the largest overlap of the contact so far, is the contact's
// history (m), kept per pair and per particle-wall contact and reset when the surfaces separate.
//
// Tangential: a linear spring k_t = (2/7) k1 capped by Coulomb's mu F_n, without a dashpot. The
// study paired the normal law with Walton's tangential law (a Mindlin-Deresiewicz-like spring
// whose stiffness falls as the tangential force nears mu F_n); this is its small-slip stiffness
// without that softening, the simplification SPEC allows and docs/physics.md states.
#pragma once

#include <algorithm>

#include "dem/laws/contact_stiffness.hpp"

namespace dem {

struct WaltonBraun {
  static constexpr bool has_history = true;

  struct Params {
    double loading_stiffness_n_m = 0;    // k1
    double unloading_stiffness_n_m = 0;  // k2 = k1 / e^2
    double tangential_stiffness_n_m = 0;

    static Params from_material(double loading_stiffness_n_m, double restitution) {
      return {loading_stiffness_n_m, loading_stiffness_n_m / (restitution * restitution),
              (2.0 / 7.0) * loading_stiffness_n_m};
    }
  };

  static ContactStiffness evaluate(const Params& p, double overlap_m, double /*effective_radius_m*/,
                                   double /*effective_mass_kg*/, double& max_overlap_m) {
    max_overlap_m = std::max(max_overlap_m, overlap_m);
    // k2 (delta - delta_0) = k2 delta - (k2 - k1) delta_max: equal to k1 delta on the loading
    // line (delta = delta_max), below it everywhere else.
    const double unloading_force_n =
        p.unloading_stiffness_n_m * overlap_m -
        (p.unloading_stiffness_n_m - p.loading_stiffness_n_m) * max_overlap_m;
    const double force_n =
        std::max(0.0, std::min(p.loading_stiffness_n_m * overlap_m, unloading_force_n));
    return {force_n, 0.0, p.tangential_stiffness_n_m, 0.0};
  }
};

}  // namespace dem
