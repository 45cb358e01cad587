// Beverloo's law for a slot outlet (docs/physics.md, Correlations):
//   W = C * rho_b * sqrt(g) * T * (W_o - k d)^(3/2)
// with W the discharge rate (kg/s), rho_b the bulk density (kg/m^3), g gravity (m/s^2), T the slot
// length, i.e. the hopper thickness (m), W_o the outlet width (m) and d the particle diameter (m).
// C (the discharge coefficient) and k (the empty-annulus width in diameters) are dimensionless and
// fitted to an outlet-width sweep by nonlinear least squares. The fit derives its starting point
// from the data (W^(2/3) is linear in W_o) and never assumes the published C ~ 1, k ~ 1.5.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace analysis {

// The quantities of Beverloo's law that are measured, not fitted.
struct SlotBeverlooSetup {
  double bulk_density_kg_m3 = 0;
  double gravity_m_s2 = 0;
  double slot_thickness_m = 0;     // T
  double particle_diameter_m = 0;  // d
};

// One run of the sweep.
struct BeverlooPoint {
  double outlet_width_m = 0;
  double rate_kg_s = 0;
  // The rate's standard error (kg/s), e.g. from replicates. Only when every point has one and all
  // are > 0 does the fit weight points by 1/se^2; otherwise all points weigh the same.
  std::optional<double> rate_standard_error_kg_s;
};

struct FittedParameter {
  double value = 0;
  double standard_error = 0;
  double ci95_lower = 0;  // value -/+ t_{0.975, n-2} * standard_error
  double ci95_upper = 0;
};

struct BeverlooFit {
  FittedParameter discharge_coefficient;      // C, dimensionless
  FittedParameter empty_annulus_coefficient;  // k, dimensionless (multiples of d)
  // cov(C, k), scaled as the standard errors are: with their squares, the parameters' covariance
  // matrix, which a prediction at a new outlet width needs (C and k are strongly correlated).
  double coefficient_covariance = 0;
  // 1 - (residual sum of squares) / (total sum of squares about the mean), both weighted as the
  // fit was.
  double r_squared = 0;
  std::vector<double> residuals_kg_s;  // observed - fitted rate, in the order of the input points
  std::size_t points = 0;
  std::size_t degrees_of_freedom = 0;       // points - 2
  double sum_squared_residuals_kg2_s2 = 0;  // unweighted sum of residuals_kg_s squared
  // Whether points were weighted by 1/se^2. Either way the parameters' standard errors scale with
  // the observed scatter about the fit (the weights set the points' relative precision only),
  // which is what makes the Student t intervals with n - 2 degrees of freedom apply.
  bool weighted = false;
};

// Exactly one of the two is set: the fit, or why it was refused.
struct BeverlooFitOutcome {
  std::optional<BeverlooFit> fit;
  std::string error;
};

// Beverloo's slot rate (kg/s) for given C and k; 0 where W_o <= k d (the law has no flow there).
double beverloo_slot_rate_kg_s(double discharge_coefficient, double empty_annulus_coefficient,
                               double outlet_width_m, const SlotBeverlooSetup& setup);
// Its inverse: the outlet width (m) whose rate is rate_kg_s > 0,
// k d + (W / (C rho_b sqrt(g) T))^(2/3).
double beverloo_slot_outlet_width_m(double discharge_coefficient, double empty_annulus_coefficient,
                                    double rate_kg_s, const SlotBeverlooSetup& setup);

// Fits C and k. Refused (error set) for fewer than 3 points or 3 distinct outlet widths, for a
// rate that is not > 0, for a setup or outlet width that is not > 0, when the rates do not grow
// with the outlet width, when the least-squares solution puts some point at W_o <= k d (outside
// the law's domain), and when the iteration does not converge.
BeverlooFitOutcome fit_beverloo_slot(std::span<const BeverlooPoint> points,
                                     const SlotBeverlooSetup& setup);

// The law with its exponent free, to tell whether 3/2 holds on the data:
//   W = C * rho_b * sqrt(g) * T * d^(3/2 - n) * (W_o - k d)^n
// (C stays dimensionless; at n = 3/2 this is the law above). C, k and n are fitted together from
// the 3/2 fit's C and k and n = 3/2; intervals use Student t with points - 3 degrees of freedom.
struct BeverlooFreeExponentFit {
  FittedParameter discharge_coefficient;      // C, dimensionless
  FittedParameter empty_annulus_coefficient;  // k, multiples of d
  FittedParameter exponent;                   // n, dimensionless
  double r_squared = 0;                       // weighted as the fit was
  std::size_t points = 0;
  std::size_t degrees_of_freedom = 0;  // points - 3
  bool weighted = false;               // points weighted by 1/se^2, as in the 3/2 fit
};

// Exactly one of the two is set.
struct BeverlooFreeExponentFitOutcome {
  std::optional<BeverlooFreeExponentFit> fit;
  std::string error;
};

// three_halves is fit_beverloo_slot's outcome on the same points and setup, the start. Refused
// where it was, with fewer than 4 distinct outlet widths, and where the solution leaves the law's
// domain, does not converge or cannot separate the three parameters.
BeverlooFreeExponentFitOutcome fit_beverloo_slot_free_exponent(
    std::span<const BeverlooPoint> points, const SlotBeverlooSetup& setup,
    const BeverlooFitOutcome& three_halves);

}  // namespace analysis
