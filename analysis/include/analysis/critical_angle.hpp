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

}  // namespace analysis
