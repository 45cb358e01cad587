// Critical hopper half-angle theta_c from an angle sweep (docs/physics.md, Correlations, "Hopper
// angle"): the discharge rate W (kg/s) is insensitive to the half-angle theta (degrees from the
// vertical) above a critical angle and rises rapidly below it. With
//   plateau   = the mean rate over the plateau angles (the largest ones, see below), and
//   threshold = plateau * (1 + threshold_fraction),
// theta_c is found by scanning the angles downward from the smallest plateau angle: at the first
// angle theta_j whose rate exceeds the threshold, theta_c is the angle where the straight line
// between (theta_j, W_j) and the next angle up (theta_{j+1}, W_{j+1}), whose rate is still at or
// below the threshold, crosses the threshold:
//   theta_c = theta_j + (threshold - W_j) (theta_{j+1} - theta_j) / (W_{j+1} - W_j).
// Replicates (several runs at one angle, e.g. a seed sweep) are averaged first; every distinct
// angle then counts once, in the plateau and in the scan.
//
// The second estimator, fit_broken_line_critical_angle, needs no threshold: it fits a continuous
// two-segment line (a plateau and a rise below it) and takes its breakpoint as theta_c.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace analysis {

// One run of the sweep.
struct AngleRatePoint {
  double half_angle_deg = 0;  // theta, in (0, 90]; 90 is a flat-bottomed bin
  double rate_kg_s = 0;       // W > 0
};

struct CriticalAngleOptions {
  // theta_c is where the rate first exceeds the plateau by this fraction (> 0).
  double threshold_fraction = 0.10;
  // The plateau is the angles >= this (at least 2 of them, and at least one angle below them).
  // By default it is the angles in the upper third of the sampled range,
  //   theta >= theta_max - (theta_max - theta_min) / 3,
  // or the two largest angles if that third holds fewer than two.
  std::optional<double> plateau_min_angle_deg;
};

// One distinct angle of the sweep, its replicates averaged.
struct AngleMeanRate {
  double half_angle_deg = 0;
  double mean_rate_kg_s = 0;
  std::size_t replicates = 0;  // runs averaged into mean_rate_kg_s
};

struct CriticalAngle {
  double critical_angle_deg = 0;   // theta_c
  double plateau_rate_kg_s = 0;    // mean of the plateau angles' mean rates
  double threshold_rate_kg_s = 0;  // plateau_rate_kg_s * (1 + threshold_fraction)
  // Every distinct angle of the sweep in ascending order; the plateau is the last
  // plateau_angle_count of them.
  std::vector<AngleMeanRate> angles;
  std::size_t plateau_angle_count = 0;
  // The two angles theta_c was interpolated between: the first above the threshold, scanning
  // down, and the next angle up.
  double bracket_lower_angle_deg = 0;
  double bracket_upper_angle_deg = 0;
};

// Exactly one of the two is set: the estimate, or why it was refused.
struct CriticalAngleOutcome {
  std::optional<CriticalAngle> estimate;
  std::string error;
};

// Estimates theta_c. Refused (error set) for an angle outside (0, 90] or not finite, a rate that is
// not finite and > 0, a threshold_fraction that is not finite and > 0, fewer than 4 distinct
// angles, a plateau of fewer than 2 angles or with no angle below it, a plateau angle whose rate
// is itself above the threshold (the rise begins inside the plateau), and a sweep whose rate
// never exceeds the threshold (theta_c is then below the smallest angle sampled). Angles within
// 1e-9 degrees of each other are one angle.
CriticalAngleOutcome estimate_critical_angle(std::span<const AngleRatePoint> points,
                                             const CriticalAngleOptions& options = {});

// The broken-line (continuous two-phase) regression of the rate on the half-angle,
//   W(theta) = W_p + s * max(0, theta_c - theta),
// a plateau W_p (kg/s) above the breakpoint theta_c (degrees) and a straight rise of slope s
// (kg/s per degree, > 0) below it, fitted by least squares to every run (replicates are points
// of their own). The least-squares breakpoint is found exactly, after Hudson (1966), "Fitting
// segmented curves whose join points have to be estimated", J. Am. Stat. Assoc. 61, 1097-1129:
// for each interval between adjacent distinct angles, the line through the runs below it and the
// mean of the runs above it meet at one angle, a candidate if it lies inside the interval; every
// distinct angle is a candidate too (a breakpoint on a sampled angle). The breakpoint is searched
// between the second-smallest and the second-largest distinct angle, so that each segment rests
// on at least two angles.
//
// Its 95% interval is the profile-likelihood (F) interval of the breakpoint (Lerman 1980,
// "Fitting segmented regression models by grid search", Appl. Statist. 29, 77-84): the
// breakpoints t whose least-squares line, W_p and s refitted with theta_c held at t, has
//   SSE(t) <= SSE_min (1 + F(0.95; 1, N - 3) / (N - 3)),   F(0.95; 1, nu) = t(0.975, nu)^2,
// over N runs, scanned over the whole sampled range [theta_1, theta_m] (a breakpoint below the
// second angle is as plausible as the data allow, even if the estimate is not sought there).
// The interval is the hull of that set. It needs no replicates (the scatter is the residuals'),
// and on synthetic sweeps of the study's design it covers the true breakpoint 95% of the time,
// where a percentile bootstrap over three replicates covers 77% (84% with its deviations scaled
// by sqrt(n / (n - 1)); docs/physics.md).
struct BrokenLineAngle {
  double critical_angle_deg = 0;                // theta_c, the breakpoint
  double plateau_rate_kg_s = 0;                 // W_p
  double slope_kg_s_per_deg = 0;                // s: the rate gained per degree below theta_c
  double residual_standard_deviation_kg_s = 0;  // sqrt(SSE_min / (N - 3))
  // theta_c is the second-smallest or second-largest distinct angle: the search's edge, so the
  // knee may lie beyond the sampled angles.
  bool at_search_edge = false;
  double ci95_lower_deg = 0;  // the profile-likelihood interval of theta_c
  double ci95_upper_deg = 0;
  // The interval reaches the smallest (largest) angle sampled: it is open on that side, the
  // data cannot exclude a breakpoint beyond it.
  bool ci95_open_below = false;
  bool ci95_open_above = false;
};

struct BrokenLineAngleOutcome {
  std::optional<BrokenLineAngle> estimate;
  std::string error;
};

// Fits the broken line. Refused (error set) for the points estimate_critical_angle refuses, fewer
// than 4 distinct angles, and data whose best fit does not rise toward small angles (s <= 0).
BrokenLineAngleOutcome fit_broken_line_critical_angle(std::span<const AngleRatePoint> points);

}  // namespace analysis
