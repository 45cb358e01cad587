// What a sweep's fitted correlation predicts (`hopper predict`, docs/cli.md): the discharge rate at
// a Bond number, half-angle and outlet width with a 95% prediction interval for one new run, and
// the inverse, the outlet width that gives a target rate.
//
// The correlation is the Beverloo fit of the sweep's outlet series at exactly that Bond number
// (and half-angle and liquid content) when there is one; otherwise the modified Beverloo law,
// C(Bo) of the fitted form with k held at the cohesionless value, at the half-angle and liquid
// content C(Bo) was fitted at (sweep_fit.hpp). Its bulk density is interpolated linearly in Bo
// between the two series that bracket Bo (the nearest series outside their range).
//
// The interval is W +- t(0.975, dof) sqrt(var_fit + var_run) (a prediction interval of nonlinear
// least squares, first order):
//   var_fit  the fitted parameters' covariance propagated to W. For a series, C and k with their
//            covariance. For the modified law, C(Bo)'s curve error and the scatter of a further Bo
//            group's C about the curve (CoefficientBondFit::new_point_variance), with k held at
//            the dry value as the C were fitted: its error moves every C alike, so within the
//            fitted widths the curve has absorbed it (outside them the warning says so).
//   var_run  the scatter of one run about the mean of its point, taken proportional to the rate
//            (r W^2). With replicates, r is their pure error, pooled over the points:
//            sum (n_i - 1) s_i^2 / W_i^2 / sum (n_i - 1), s_i the standard deviation of the n_i
//            runs at point i, with sum (n_i - 1) degrees of freedom. Without, from the fit's
//            residuals e_i: (sum (e_i / W_i)^2 / dof) / mean(1/n_i), a mean of n_i runs
//            scattering as sigma^2 / n_i. For the modified law, r pooled over the C(Bo) series,
//            weighted by their degrees of freedom.
//   dof      var_fit's is the fit's points - 2 (for the modified law, the C(Bo) fit's). Where
//            var_run is an independent estimate (pure error, or the modified law's pooled r) the
//            two are combined with Welch and Satterthwaite's effective degrees of freedom.
// Outside the fitted outlet widths or Bond numbers the prediction is an extrapolation; it is still
// given, with a warning saying so.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "analysis/sweep_fit.hpp"

namespace analysis {

// Where to predict. The half-angle and liquid content may be left out where the sweep's
// correlation leaves only one choice.
struct PredictionPoint {
  double bond_number = 0;
  std::optional<double> half_angle_deg;
  std::optional<double> liquid_content;  // V/V_p
};

enum class PredictionCorrelation { series_beverloo, modified_beverloo };

struct Prediction {
  double bond_number = 0;
  double half_angle_deg = 0;
  double liquid_content = 0;
  double outlet_width_m = 0;  // as asked, or predicted
  double rate_kg_s = 0;       // predicted, or as asked
  // The 95% interval of what was predicted: of one new run's rate (kg/s) at the asked width, or
  // of the outlet width (m) whose runs' 95% prediction interval holds the asked rate (the inverse
  // of the prediction band). An upper width of +infinity means no width excludes the rate.
  double lower = 0;
  double upper = 0;
  double degrees_of_freedom = 0;  // of the interval's t
  PredictionCorrelation correlation = PredictionCorrelation::series_beverloo;
  double discharge_coefficient = 0;      // C at Bo
  double empty_annulus_coefficient = 0;  // k, multiples of d
  std::string correlation_text;          // which fit, with its parameters
  std::vector<std::string> warnings;     // each way the point lies outside the fitted range
};

// Exactly one of the two is set.
struct PredictionOutcome {
  std::optional<Prediction> prediction;
  std::string error;
};

// Refused when the sweep has no correlation for the point (no series at that Bo and no C(Bo), or
// not at that half-angle or content; the error names what there is), and where W_o <= k d.
PredictionOutcome predict_rate(const SweepFit& fit, const PredictionPoint& point,
                               double outlet_width_m);

// The inverse, for a rate > 0: W_o = k d + (W / (C rho_b sqrt(g) T))^(2/3).
PredictionOutcome predict_outlet_width(const SweepFit& fit, const PredictionPoint& point,
                                       double rate_kg_s);

}  // namespace analysis
