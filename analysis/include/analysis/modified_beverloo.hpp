// The modified Beverloo law of the wet study (docs/physics.md, Correlations): the 3/2 law is kept
// and the discharge coefficient depends on the Bond number Bo (liquid-bridge cohesion over particle
// weight, dimensionless):
//   W = C(Bo) * rho_b * sqrt(g) * T * (W_o - k d)^(3/2)
// with the quantities and SI units of beverloo.hpp. It is fitted in two stages:
//  1. C per Bond number, from that Bo group's outlet-width sweep, with the empty-annulus
//     coefficient k held at its cohesionless value (fit_discharge_coefficient);
//  2. C(Bo) with one of three stated forms, each with two parameters (fit_coefficient_vs_bond):
//       linear       C = C0 + a Bo
//       exponential  C = C0 exp(-Bo / Bo_c),  Bo_c > 0
//       power law    C = C0 (1 + Bo)^(-n)
//     The power law is written in 1 + Bo because Bo = 0 is the dry reference point of every sweep
//     and a bare Bo^(-n) diverges there; with 1 + Bo, C0 is the dry coefficient C(0) in all three
//     forms. The user picks a form, or the best by AIC is reported with every candidate's score.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/beverloo.hpp"

namespace analysis {

// ---- Stage 1: C of one Bo group, k held fixed ---------------------------------------------------

struct DischargeCoefficientFit {
  // C, dimensionless. Its interval is value -/+ t_{0.975, n-1} * standard_error: one fitted
  // parameter, n - 1 residual degrees of freedom.
  FittedParameter discharge_coefficient;
  double empty_annulus_coefficient = 0;  // k as given (held fixed), in multiples of d
  // 1 - (residual sum of squares) / (total sum of squares about the mean), both weighted as the
  // fit was. The line goes through the origin, so this can be negative for a sweep whose rates
  // vary less than the law says they should; std::nullopt when every rate is the same (nothing to
  // explain).
  std::optional<double> r_squared;
  std::vector<double> residuals_kg_s;  // observed - fitted rate, in the order of the input points
  std::size_t points = 0;
  std::size_t degrees_of_freedom = 0;       // points - 1
  double sum_squared_residuals_kg2_s2 = 0;  // unweighted sum of residuals_kg_s squared
  // Whether points were weighted by 1/se^2 (the rule of BeverlooPoint). Either way the standard
  // error scales with the observed scatter about the fit.
  bool weighted = false;
};

// Exactly one of the two is set: the fit, or why it was refused.
struct DischargeCoefficientFitOutcome {
  std::optional<DischargeCoefficientFit> fit;
  std::string error;
};

// Fits C for one Bo group with k fixed. With k fixed the law is linear in C, W_i = C x_i with
// x_i = rho_b sqrt(g) T (W_o,i - k d)^(3/2), so C is the least-squares slope through the origin,
// sum(w x W) / sum(w x^2), exactly (no iteration). The setup is per call because each Bo group
// has its own measured bulk density. Refused (error set) for fewer than 2 points, a setup, outlet
// width or rate that is not finite and > 0, a k that is not finite, and a point with
// W_o <= k d (the law has no flow there).
DischargeCoefficientFitOutcome fit_discharge_coefficient(std::span<const BeverlooPoint> points,
                                                         const SlotBeverlooSetup& setup,
                                                         double empty_annulus_coefficient);

// ---- Stage 2: C(Bo) ---------------------------------------------------------------------------

enum class CoefficientBondForm { linear, exponential, power_law };

inline constexpr CoefficientBondForm all_coefficient_bond_forms[] = {
    CoefficientBondForm::linear, CoefficientBondForm::exponential, CoefficientBondForm::power_law};

// "linear", "exponential", "power_law".
std::string_view to_string(CoefficientBondForm form);
// The inverse of to_string (exact, lower case); std::nullopt for any other text.
std::optional<CoefficientBondForm> parse_coefficient_bond_form(std::string_view text);
// The symbol of the form's second parameter: "a", "Bo_c", "n".
std::string_view bond_parameter_symbol(CoefficientBondForm form);

// C(Bo) of the form for C0 = dry_coefficient and its second parameter (a, Bo_c or n).
double coefficient_at_bond(CoefficientBondForm form, double dry_coefficient, double bond_parameter,
                           double bond_number);

// C(Bo) of a fitted form and the standard error of the curve there, from the parameters'
// covariance (first-order error propagation); the scatter of a further group about the curve,
// new_point_variance, is not in it.
struct CoefficientEstimate {
  double value = 0;
  double standard_error = 0;
};

struct CoefficientBondFit;
CoefficientEstimate coefficient_on_curve(CoefficientBondForm form, const CoefficientBondFit& fit,
                                         double bond_number);

// One Bo group's result of stage 1.
struct BondCoefficient {
  double bond_number = 0;            // Bo >= 0, dimensionless
  double discharge_coefficient = 0;  // C > 0, dimensionless
  // C's standard error, e.g. DischargeCoefficientFit::discharge_coefficient.standard_error. Only
  // when every point has one and all are > 0 does the fit weight points by 1/se^2.
  std::optional<double> discharge_coefficient_standard_error;
};

struct CoefficientBondFit {
  // Both intervals are value -/+ t_{0.975, n-2} * standard_error, from the parameters' covariance
  // at the least-squares solution scaled by the observed scatter (as in beverloo.hpp).
  FittedParameter dry_coefficient;  // C0 = C(0), dimensionless
  // a (per unit Bo) for the linear form, Bo_c for the exponential, n for the power law. The
  // exponential is fitted in the decay rate 1/Bo_c, which stays finite when C hardly falls;
  // Bo_c's standard error follows by the delta method, se(1/Bo_c) * Bo_c^2.
  FittedParameter bond_parameter;
  // cov(C0, bond_parameter), bond_parameter as reported (Bo_c, not 1/Bo_c), scaled as the
  // standard errors are.
  double parameter_covariance = 0;
  // The variance of a further Bo group's C about the curve: the residual variance, the weighted
  // sum of squares over the degrees of freedom, times the mean se^2 of the points when weighted.
  double new_point_variance = 0;
  std::vector<double> residuals;  // observed - fitted C, in the order of the input points
  // Unweighted sum of residuals squared, and the weighted one the fit minimised (equal when
  // unweighted).
  double sum_squared_residuals = 0;
  double weighted_sum_squared_residuals = 0;
  // Akaike's information criterion in its least-squares form,
  //   AIC = n ln(weighted_sum_squared_residuals / n) + 2 p,  p = 2 fitted parameters,
  // which treats the residual variance as unknown, as the standard errors do. Only differences
  // between forms mean anything, and every form has the same p, so neither counting the variance
  // as a third parameter nor the small-sample AICc correction 2p(p+1)/(n-p-1) would change the
  // ranking: both add the same amount to every form. -infinity for a perfect fit (no residual).
  double aic = 0;
  std::size_t points = 0;
  std::size_t degrees_of_freedom = 0;  // points - 2
  bool weighted = false;
  int iterations = 0;  // Levenberg-Marquardt steps taken to converge
};

// One form's fit, or why that form was refused.
struct CoefficientBondCandidate {
  CoefficientBondForm form = CoefficientBondForm::linear;
  std::optional<CoefficientBondFit> fit;
  std::string error;
};

struct CoefficientBondFitOutcome {
  // Every form, in the order of all_coefficient_bond_forms (so candidates[int(form)] is that
  // form), each fitted or refused on its own.
  std::vector<CoefficientBondCandidate> candidates;
  // Index into candidates of the reported fit: the forced form, or else the fitted form of least
  // AIC (the first of equals). std::nullopt when that form (or, unforced, every form) was refused,
  // and then error says why.
  std::optional<std::size_t> selected;
  bool selected_by_aic = false;  // false when the caller forced the form
  std::string error;
};

// Fits C(Bo) with every form, each by Levenberg-Marquardt on C itself (weighted by 1/se^2 when
// every point has a se > 0) started from the data: the linear form from its own linear least
// squares, the exponential and power law from the straight lines of ln C against Bo and against
// ln(1 + Bo). A form is refused for fewer than 3 points (2 parameters + 1), fewer than 3 distinct
// Bo values, a Bo that is not finite and >= 0 or a C that is not finite and > 0, an iteration that
// does not converge, parameters the data cannot separate, and (exponential only) C that does not
// decay with Bo (Bo_c would be <= 0). forced_form selects that form whatever the AIC says; every
// form is still fitted so that the scores can be compared.
CoefficientBondFitOutcome fit_coefficient_vs_bond(
    std::span<const BondCoefficient> points,
    std::optional<CoefficientBondForm> forced_form = std::nullopt);

}  // namespace analysis
