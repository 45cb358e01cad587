// Viscous squeeze film of a liquid bridge (docs/physics.md, Wet cohesion, eq. 6; Lian et al. 1998).
//
//   F_vf = -6 pi eta R* v_n R* / max(h, h_min)            N, along the line of centres
// with eta the viscosity (Pa s), R* the effective radius (eq. 7; R for a wall), v_n the normal
// relative velocity (m/s, > 0 separating) and h the surface gap (m), floored at the asperity
// height h_min so that the force stays bounded as the surfaces touch. It opposes the normal
// motion: it resists approach and separation alike. Acts only while a bridge exists; the
// tangential viscous force is neglected, as in the study.
// As a dashpot of coefficient c = 6 pi eta R*^2 / h_min it limits an explicit step to
// dt < 2 m*/c, and to dt < m*/c for a response that does not overshoot (the bound the scene
// validation enforces).
#pragma once

#include <numbers>

namespace dem {

struct SqueezeFilm {
  struct Params {
    double viscosity_pa_s = 0;
    double min_gap_m = 0;
  };

  static double normal_force_n(const Params& p, double gap_m, double effective_radius_m,
                               double normal_speed_m_s) {
    return force_at_floored_gap_n(p, gap_m > p.min_gap_m ? gap_m : p.min_gap_m, effective_radius_m,
                                  normal_speed_m_s);
  }

  // The same at touching or overlapping surfaces, whose gap is floored at h_min, N.
  static double contact_force_n(const Params& p, double effective_radius_m,
                                double normal_speed_m_s) {
    return force_at_floored_gap_n(p, p.min_gap_m, effective_radius_m, normal_speed_m_s);
  }

  static double force_at_floored_gap_n(const Params& p, double floored_gap_m,
                                       double effective_radius_m, double normal_speed_m_s) {
    return -6 * std::numbers::pi * p.viscosity_pa_s * effective_radius_m * effective_radius_m *
           normal_speed_m_s / floored_gap_m;
  }

  static double damping_coefficient_n_s_m(const Params& p, double effective_radius_m) {
    return 6 * std::numbers::pi * p.viscosity_pa_s * effective_radius_m * effective_radius_m /
           p.min_gap_m;
  }
};

}  // namespace dem
