#include "analysis/critical_angle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "standard_normal.hpp"

namespace {

using analysis::AngleRatePoint;
using analysis::CriticalAngleOptions;
using analysis::estimate_critical_angle;

// The synthetic sweep: a flat plateau of 0.05 kg/s at and above 35 degrees and a straight rise of
// 2% of the plateau per degree below it. The rate exceeds the plateau by a fraction f at
// 35 - f / 0.02 degrees: 30 degrees for the default 10%.
constexpr double plateau_rate_kg_s = 0.05;
constexpr double kink_deg = 35.0;
constexpr double rise_per_deg = 0.02;

double synthetic_rate_kg_s(double half_angle_deg) {
  if (half_angle_deg >= kink_deg) return plateau_rate_kg_s;
  return plateau_rate_kg_s * (1.0 + rise_per_deg * (kink_deg - half_angle_deg));
}

std::vector<AngleRatePoint> sweep(const std::vector<double>& angles_deg) {
  std::vector<AngleRatePoint> points;
  for (const double angle_deg : angles_deg) {
    points.push_back({angle_deg, synthetic_rate_kg_s(angle_deg)});
  }
  return points;
}

// 25 and 32 degrees both lie on the straight rise and bracket 30, so linear interpolation between
// them is exact: the only error is rounding, hence the 1e-12 degree tolerance.
const std::vector<double> angles_deg = {10, 20, 25, 32, 40, 50, 60, 70, 80, 90};

TEST(CriticalAngle, RecoversTheAngleWhereTheRiseCrossesTheThreshold) {
  const auto outcome = estimate_critical_angle(sweep(angles_deg));
  ASSERT_TRUE(outcome.estimate) << outcome.error;
  EXPECT_TRUE(outcome.error.empty());
  const auto& estimate = *outcome.estimate;
  EXPECT_NEAR(estimate.critical_angle_deg, 30.0, 1e-12);
  EXPECT_NEAR(estimate.plateau_rate_kg_s, plateau_rate_kg_s, 1e-15);
  EXPECT_NEAR(estimate.threshold_rate_kg_s, 1.1 * plateau_rate_kg_s, 1e-15);
  EXPECT_EQ(estimate.bracket_lower_angle_deg, 25.0);
  EXPECT_EQ(estimate.bracket_upper_angle_deg, 32.0);
  // Default plateau: the upper third of 10..90 degrees, i.e. angles >= 63.3: 70, 80 and 90.
  EXPECT_EQ(estimate.plateau_angle_count, 3u);
  ASSERT_EQ(estimate.angles.size(), angles_deg.size());
  EXPECT_EQ(estimate.angles[estimate.angles.size() - 3].half_angle_deg, 70.0);
  for (const auto& angle : estimate.angles) EXPECT_EQ(angle.replicates, 1u);
}

// A bracket that straddles the kink is interpolated as a straight line all the same: between
// (25 deg, 0.06 kg/s) and (40 deg, 0.05 kg/s) the line crosses 0.055 kg/s at 32.5 degrees, not at
// the true 30. That is the estimator's stated resolution, set by the angles sampled.
TEST(CriticalAngle, InterpolatesLinearlyBetweenTheBracketingAngles) {
  const auto outcome = estimate_critical_angle(sweep({10, 15, 25, 40, 60, 75, 90}));
  ASSERT_TRUE(outcome.estimate) << outcome.error;
  EXPECT_NEAR(outcome.estimate->critical_angle_deg, 32.5, 1e-12);
  EXPECT_EQ(outcome.estimate->bracket_lower_angle_deg, 25.0);
  EXPECT_EQ(outcome.estimate->bracket_upper_angle_deg, 40.0);
  // Upper third of 10..90: 75 and 90.
  EXPECT_EQ(outcome.estimate->plateau_angle_count, 2u);
}

// The default plateau is at least the two largest angles, even when the upper third holds one.
TEST(CriticalAngle, DefaultPlateauHoldsAtLeastTwoAngles) {
  const auto outcome = estimate_critical_angle(sweep({10, 20, 25, 32, 40, 90}));
  ASSERT_TRUE(outcome.estimate) << outcome.error;
  EXPECT_EQ(outcome.estimate->plateau_angle_count, 2u);
  EXPECT_NEAR(outcome.estimate->plateau_rate_kg_s, plateau_rate_kg_s, 1e-15);
  EXPECT_NEAR(outcome.estimate->critical_angle_deg, 30.0, 1e-12);
}

// A seed sweep gives several runs per angle: they are averaged (here symmetric +-3% scatter about
// the curve, so the means are the curve to rounding) and counted, not refused.
TEST(CriticalAngle, AveragesReplicatesAtTheSameAngle) {
  std::vector<AngleRatePoint> points;
  for (const double angle_deg : angles_deg) {
    const double rate_kg_s = synthetic_rate_kg_s(angle_deg);
    points.push_back({angle_deg, rate_kg_s * 1.03});
    points.push_back({angle_deg, rate_kg_s * 0.97});
    if (angle_deg != 90.0) points.push_back({angle_deg, rate_kg_s});
  }
  const auto outcome = estimate_critical_angle(points);
  ASSERT_TRUE(outcome.estimate) << outcome.error;
  const auto& estimate = *outcome.estimate;
  EXPECT_NEAR(estimate.critical_angle_deg, 30.0, 1e-9);
  EXPECT_NEAR(estimate.plateau_rate_kg_s, plateau_rate_kg_s, 1e-15);
  ASSERT_EQ(estimate.angles.size(), angles_deg.size());
  for (std::size_t i = 0; i < estimate.angles.size(); ++i) {
    EXPECT_EQ(estimate.angles[i].half_angle_deg, angles_deg[i]);
    EXPECT_EQ(estimate.angles[i].replicates, angles_deg[i] == 90.0 ? 2u : 3u);
    EXPECT_NEAR(estimate.angles[i].mean_rate_kg_s, synthetic_rate_kg_s(angles_deg[i]), 1e-15);
  }
}

TEST(CriticalAngle, HonoursAChosenPlateauAndThreshold) {
  CriticalAngleOptions options;
  options.plateau_min_angle_deg = 40.0;
  options.threshold_fraction = 0.15;  // crossed at 35 - 0.15 / 0.02 = 27.5 degrees
  const auto outcome = estimate_critical_angle(sweep(angles_deg), options);
  ASSERT_TRUE(outcome.estimate) << outcome.error;
  EXPECT_EQ(outcome.estimate->plateau_angle_count, 6u);  // 40 .. 90
  EXPECT_NEAR(outcome.estimate->threshold_rate_kg_s, 1.15 * plateau_rate_kg_s, 1e-15);
  EXPECT_NEAR(outcome.estimate->critical_angle_deg, 27.5, 1e-12);
}

// Unordered input is sorted first.
TEST(CriticalAngle, AcceptsAnglesInAnyOrder) {
  std::vector<AngleRatePoint> points = sweep(angles_deg);
  std::swap(points[0], points[7]);
  std::swap(points[2], points[9]);
  const auto outcome = estimate_critical_angle(points);
  ASSERT_TRUE(outcome.estimate) << outcome.error;
  EXPECT_NEAR(outcome.estimate->critical_angle_deg, 30.0, 1e-12);
}

void expect_refused(const std::vector<AngleRatePoint>& points, const CriticalAngleOptions& options,
                    const std::string& message_part) {
  const auto outcome = estimate_critical_angle(points, options);
  EXPECT_FALSE(outcome.estimate);
  EXPECT_NE(outcome.error.find(message_part), std::string::npos) << outcome.error;
}

TEST(CriticalAngle, RefusesASweepWhoseRateNeverRises) {
  // Only angles on the plateau and just below the kink (at most 6% above the plateau).
  expect_refused(sweep({32, 40, 50, 60, 70, 90}), {},
                 "the rate never rises above the plateau (0.05 kg/s) by 10% within the sampled "
                 "angles: theta_c is below the smallest angle sampled (32 deg)");
}

TEST(CriticalAngle, RefusesFewerThanFourDistinctAngles) {
  std::vector<AngleRatePoint> points = sweep({20, 50, 90});
  const std::vector<AngleRatePoint> replicates = points;
  points.insert(points.end(), replicates.begin(), replicates.end());
  expect_refused(points, {}, "needs at least 4 distinct half-angles, got 3 (from 6 runs");
}

TEST(CriticalAngle, RefusesAChosenPlateauThatCannotServe) {
  CriticalAngleOptions options;
  options.plateau_min_angle_deg = 85.0;
  expect_refused(sweep(angles_deg), options,
                 "the plateau (half-angles >= 85 deg) holds 1 angle(s); it needs at least 2");
  options.plateau_min_angle_deg = 5.0;
  expect_refused(sweep(angles_deg), options, "holds every angle sampled, leaving none below it");
  // From 20 degrees up the mean is 0.0531 kg/s, so 20 degrees (0.065 kg/s) is above the
  // threshold inside the plateau itself.
  options.plateau_min_angle_deg = 20.0;
  expect_refused(sweep(angles_deg), options,
                 "the plateau angle 20 deg has rate 0.065 kg/s, above the threshold");
}

TEST(CriticalAngle, RefusesInvalidInputs) {
  std::vector<AngleRatePoint> points = sweep(angles_deg);
  points[9].half_angle_deg = 95.0;
  expect_refused(points, {}, "point 9 has half-angle 95 deg; half-angles lie in (0, 90]");
  points = sweep(angles_deg);
  points[3].rate_kg_s = 0.0;
  expect_refused(points, {}, "point 3 has rate 0 kg/s; every rate must be finite and > 0");
  CriticalAngleOptions options;
  options.threshold_fraction = 0.0;
  expect_refused(sweep(angles_deg), options, "the threshold fraction must be finite and > 0");
}

// The broken line W = W_p + s max(0, theta_c - theta) is the synthetic sweep's own form, so
// without noise the least squares recover it exactly: the tolerances are rounding.
using analysis::fit_broken_line_critical_angle;

constexpr double rise_kg_s_per_deg = plateau_rate_kg_s * rise_per_deg;

TEST(BrokenLineCriticalAngle, RecoversABreakpointBetweenTheSampledAngles) {
  // 35 degrees lies between the sampled 32 and 40: Hudson's interval candidate.
  const auto outcome = fit_broken_line_critical_angle(sweep(angles_deg));
  ASSERT_TRUE(outcome.estimate) << outcome.error;
  const auto& line = *outcome.estimate;
  EXPECT_NEAR(line.critical_angle_deg, kink_deg, 1e-9);
  EXPECT_NEAR(line.plateau_rate_kg_s, plateau_rate_kg_s, 1e-14);
  EXPECT_NEAR(line.slope_kg_s_per_deg, rise_kg_s_per_deg, 1e-14);
  // The square root of residuals that are rounding, about 1e-20 kg^2/s^2.
  EXPECT_NEAR(line.residual_standard_deviation_kg_s, 0.0, 1e-9);
  EXPECT_FALSE(line.at_search_edge);
}

TEST(BrokenLineCriticalAngle, RecoversABreakpointOnASampledAngle) {
  const auto outcome = fit_broken_line_critical_angle(sweep({10, 20, 25, 30, 35, 50, 70, 90}));
  ASSERT_TRUE(outcome.estimate) << outcome.error;
  EXPECT_NEAR(outcome.estimate->critical_angle_deg, kink_deg, 1e-9);
  EXPECT_NEAR(outcome.estimate->slope_kg_s_per_deg, rise_kg_s_per_deg, 1e-14);
}

TEST(BrokenLineCriticalAngle, IsTheLeastSquaresLineThroughNoisyRuns) {
  // Off the exact form the fit must still be the least-squares one: no breakpoint on a fine grid
  // over the search range, with the plateau and slope fitted at it, has smaller residuals.
  std::mt19937_64 engine(7);
  std::vector<AngleRatePoint> points;
  for (const double angle_deg : angles_deg) {
    for (int replicate = 0; replicate < 3; ++replicate) {
      points.push_back({angle_deg, synthetic_rate_kg_s(angle_deg) *
                                       (1.0 + 0.03 * test_noise::standard_normal(engine))});
    }
  }
  const auto outcome = fit_broken_line_critical_angle(points);
  ASSERT_TRUE(outcome.estimate) << outcome.error;
  const auto residual_squares = [&points](double breakpoint_deg) {
    double n = 0, sx = 0, sxx = 0, sy = 0, sxy = 0, syy = 0;
    for (const AngleRatePoint& p : points) {
      const double x = std::max(0.0, breakpoint_deg - p.half_angle_deg);
      n += 1;
      sx += x;
      sxx += x * x;
      sy += p.rate_kg_s;
      sxy += x * p.rate_kg_s;
      syy += p.rate_kg_s * p.rate_kg_s;
    }
    const double cxx = sxx - sx * sx / n, cxy = sxy - sx * sy / n;
    return syy - sy * sy / n - cxy * cxy / cxx;
  };
  const double fitted = residual_squares(outcome.estimate->critical_angle_deg);
  EXPECT_NEAR(fitted,
              std::pow(outcome.estimate->residual_standard_deviation_kg_s, 2) *
                  static_cast<double>(points.size() - 3),
              1e-12);
  for (double breakpoint_deg = 20.0; breakpoint_deg <= 80.0; breakpoint_deg += 0.01) {
    EXPECT_GE(residual_squares(breakpoint_deg), fitted - 1e-12) << breakpoint_deg;
  }
}

TEST(BrokenLineCriticalAngle, FlagsABreakpointAtTheSearchEdge) {
  // Only the smallest angle lies on the rise: the breakpoint cannot be placed below the second
  // angle, where the search stops, and the fit says so.
  const auto outcome = fit_broken_line_critical_angle(sweep({30, 40, 50, 60, 70}));
  ASSERT_TRUE(outcome.estimate) << outcome.error;
  EXPECT_DOUBLE_EQ(outcome.estimate->critical_angle_deg, 40.0);
  EXPECT_TRUE(outcome.estimate->at_search_edge);
}

TEST(BrokenLineCriticalAngle, AnExactLineHasAnIntervalOfZeroWidth) {
  const auto outcome = fit_broken_line_critical_angle(sweep(angles_deg));
  ASSERT_TRUE(outcome.estimate) << outcome.error;
  EXPECT_NEAR(outcome.estimate->ci95_lower_deg, kink_deg, 1e-6);
  EXPECT_NEAR(outcome.estimate->ci95_upper_deg, kink_deg, 1e-6);
  EXPECT_FALSE(outcome.estimate->ci95_open_below);
  EXPECT_FALSE(outcome.estimate->ci95_open_above);
}

// Noisy runs drawn from W_p + s max(0, theta_c - theta) with a run-to-run scatter proportional
// to the rate.
std::vector<AngleRatePoint> noisy_broken_line(std::mt19937_64& engine,
                                              const std::vector<double>& angles, int replicates,
                                              double true_breakpoint_deg, double relative_scatter) {
  constexpr double plateau_kg_s = 0.089;
  constexpr double slope_kg_s_per_deg = 0.002;
  std::vector<AngleRatePoint> points;
  for (const double angle_deg : angles) {
    const double rate_kg_s =
        plateau_kg_s + slope_kg_s_per_deg * std::max(0.0, true_breakpoint_deg - angle_deg);
    for (int replicate = 0; replicate < replicates; ++replicate) {
      points.push_back(
          {angle_deg, rate_kg_s * (1.0 + relative_scatter * test_noise::standard_normal(engine))});
    }
  }
  return points;
}

const std::vector<double> study_angles_deg = {40, 50, 55, 60, 70, 90};

// The interval's coverage over independent synthetic sweeps of docs/studies.md's design (six
// angles, the dry wedge bin's plateau and slope, 1.5% scatter), with three replicates and with
// one run per angle. 600 trials put the observed coverage within +-2.7% (3 binomial standard
// deviations) of a true 95%. The interval assumes a constant scatter and these runs' grows with
// the rate, by 25% at 40 degrees; the bound allows for that. A percentile bootstrap over the
// replicates, measured the same way, covered 0.84 with three.
TEST(BrokenLineCriticalAngle, ProfileIntervalCoversTheTrueBreakpoint) {
  constexpr double true_breakpoint_deg = 52.0;
  constexpr int trials = 600;
  for (const int replicates : {3, 1}) {
    std::mt19937_64 engine(2026);
    int covered = 0;
    for (int trial = 0; trial < trials; ++trial) {
      const auto outcome = fit_broken_line_critical_angle(
          noisy_broken_line(engine, study_angles_deg, replicates, true_breakpoint_deg, 0.015));
      ASSERT_TRUE(outcome.estimate) << outcome.error;
      if (outcome.estimate->ci95_lower_deg <= true_breakpoint_deg &&
          true_breakpoint_deg <= outcome.estimate->ci95_upper_deg) {
        ++covered;
      }
    }
    const double coverage = static_cast<double>(covered) / trials;
    EXPECT_GE(coverage, 0.923) << replicates << " replicates";
    EXPECT_LE(coverage, 0.977) << replicates << " replicates";
  }
}

TEST(BrokenLineCriticalAngle, AnIntervalReachingTheSampledEndIsOpen) {
  // Only the smallest angle is on the rise: any breakpoint between it and the next fits as well,
  // so the interval runs down to the smallest angle and says it is open there.
  std::mt19937_64 engine(5);
  const auto outcome =
      fit_broken_line_critical_angle(noisy_broken_line(engine, study_angles_deg, 3, 45.0, 0.015));
  ASSERT_TRUE(outcome.estimate) << outcome.error;
  EXPECT_TRUE(outcome.estimate->ci95_open_below);
  EXPECT_EQ(outcome.estimate->ci95_lower_deg, 40.0);
  EXPECT_FALSE(outcome.estimate->ci95_open_above);
  EXPECT_GT(outcome.estimate->ci95_upper_deg, outcome.estimate->critical_angle_deg);
}

TEST(BrokenLineCriticalAngle, RefusesARateThatDoesNotRiseTowardSmallAngles) {
  std::vector<AngleRatePoint> points;
  for (const double angle_deg : angles_deg) points.push_back({angle_deg, 0.05 + 1e-4 * angle_deg});
  const auto outcome = fit_broken_line_critical_angle(points);
  EXPECT_FALSE(outcome.estimate);
  EXPECT_NE(outcome.error.find("does not rise toward small angles"), std::string::npos)
      << outcome.error;
}

TEST(BrokenLineCriticalAngle, RefusesWhatTheThresholdEstimatorRefuses) {
  EXPECT_NE(fit_broken_line_critical_angle(sweep({20, 40, 60}))
                .error.find("needs at least 4 distinct half-angles, got 3"),
            std::string::npos);
  std::vector<AngleRatePoint> points = sweep(angles_deg);
  points[3].rate_kg_s = -1.0;
  EXPECT_NE(fit_broken_line_critical_angle(points).error.find("point 3 has rate -1 kg/s"),
            std::string::npos);
}

}  // namespace
