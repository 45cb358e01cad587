// Discharge rate W (kg/s) of a hopper run from its discharge events (docs/physics.md,
// Correlations): the slope of a least-squares line through the discharged mass M(t) over the steady
// window.
//
// The standard errors below are those of ordinary least squares, which treats the residuals as
// independent. Successive M(t) samples are strongly serially correlated (M is a running sum, and
// a transient in the flow moves many neighbouring samples together), so these standard errors are
// a LOWER BOUND on the true uncertainty of the rate. The honest uncertainty comes from the scatter
// of the rate over replicate runs (different seeds).
#pragma once

#include <cstddef>
#include <optional>
#include <span>

namespace analysis {

struct LineFit {
  double slope = 0;      // units of y per unit of x
  double intercept = 0;  // units of y: the fitted y at x = 0
  // sqrt((residual sum of squares / (n - 2)) / sum (x - mean x)^2)
  double slope_standard_error = 0;
  std::size_t points = 0;
};

struct DischargeRate {
  double rate_kg_s = 0;
  double standard_error_kg_s = 0;  // a lower bound, see the note at the top of this header
  double window_start_s = 0;       // time of the earliest event inside the steady window
  double window_end_s = 0;         // time of the latest event inside the steady window
  std::size_t points = 0;          // events inside the steady window
};

// Ordinary least-squares line y = intercept + slope x through the points (x[i], y[i]).
// std::nullopt unless there are at least 3 points among at least 3 distinct x values (the slope's
// standard error needs n - 2 > 0 residual degrees of freedom and a spread in x).
// Throws std::invalid_argument if x and y differ in length.
std::optional<LineFit> fit_line(std::span<const double> x, std::span<const double> y);

// The steady discharge rate from the discharge events: times_s[i] (s) is when the (i+1)-th
// particle left and masses_kg[i] (kg) its mass, in the order they left, so M at times_s[i] is the
// sum of masses_kg[0..i]. The steady window holds the events whose cumulative mass lies between
// window_start and window_end (fractions, e.g. 0.2 and 0.8) of the total discharged mass (the sum
// of masses_kg); the rate is the slope of the line through (t, M) over those events.
// std::nullopt if nothing was discharged or the window holds fewer than 3 events at 3 distinct
// times (several particles can leave within the same time step, hence share a time).
// Throws std::invalid_argument if the spans differ in length or unless
// 0 <= window_start < window_end <= 1.
std::optional<DischargeRate> discharge_rate(std::span<const double> times_s,
                                            std::span<const double> masses_kg, double window_start,
                                            double window_end);

}  // namespace analysis
