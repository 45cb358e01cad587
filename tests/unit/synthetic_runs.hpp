// Synthetic runs of a sweep for the fits' tests: one hopper (d = 2 mm, T = 5 mm, g = 9.81 m/s^2,
// bulk density 1500 kg/m^3) and rates that follow Beverloo's slot law exactly, so that a fit must
// give back the constants it was made from.
#pragma once

#include <cmath>

#include "analysis/sweep_fit.hpp"

namespace synthetic {

inline constexpr double kDiameterM = 0.002, kThicknessM = 0.005, kGravityM_s2 = 9.81,
                        kBulkDensityKgM3 = 1500;

inline analysis::SweepRun run(double bond, double width_m, double angle_deg, double rate_kg_s) {
  return {bond,       width_m,     angle_deg,   rate_kg_s, kBulkDensityKgM3,
          kDiameterM, kThicknessM, kGravityM_s2};
}

// W = C rho_b sqrt(g) T (W_o - k d)^(3/2), kg/s.
inline double beverloo_rate_kg_s(double c, double k, double width_m) {
  return c * kBulkDensityKgM3 * std::sqrt(kGravityM_s2) * kThicknessM *
         std::pow(width_m - k * kDiameterM, 1.5);
}

}  // namespace synthetic
