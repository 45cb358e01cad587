#include <gtest/gtest.h>

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "analysis/critical_angle.hpp"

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

}  // namespace
