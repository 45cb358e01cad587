#include "analysis/beverloo.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "standard_normal.hpp"

namespace {

using analysis::beverloo_slot_rate_kg_s;
using analysis::BeverlooPoint;
using analysis::fit_beverloo_slot;
using analysis::SlotBeverlooSetup;

constexpr double true_c = 0.58;
constexpr double true_k = 1.4;
const SlotBeverlooSetup setup{.bulk_density_kg_m3 = 1500.0,
                              .gravity_m_s2 = 9.81,
                              .slot_thickness_m = 5.6e-3,
                              .particle_diameter_m = 2.24e-3};

// Outlet widths 4, 6, ..., 14 particle diameters.
std::vector<double> sweep_widths_m() {
  std::vector<double> widths_m;
  for (int diameters = 4; diameters <= 14; diameters += 2) {
    widths_m.push_back(diameters * setup.particle_diameter_m);
  }
  return widths_m;
}

std::vector<BeverlooPoint> exact_points(double c, double k) {
  std::vector<BeverlooPoint> points;
  for (const double width_m : sweep_widths_m()) {
    points.push_back({width_m, beverloo_slot_rate_kg_s(c, k, width_m, setup), std::nullopt});
  }
  return points;
}

using test_noise::standard_normal;

bool inside(const analysis::FittedParameter& parameter, double truth) {
  return parameter.ci95_lower <= truth && truth <= parameter.ci95_upper;
}

TEST(BeverlooLaw, OutletWidthForARateInvertsTheRate) {
  for (const double width_m : sweep_widths_m()) {
    const double rate_kg_s = beverloo_slot_rate_kg_s(true_c, true_k, width_m, setup);
    EXPECT_NEAR(analysis::beverloo_slot_outlet_width_m(true_c, true_k, rate_kg_s, setup), width_m,
                1e-14);
  }
}

TEST(BeverlooFit, RecoversExactSyntheticData) {
  const auto outcome = fit_beverloo_slot(exact_points(true_c, true_k), setup);
  ASSERT_TRUE(outcome.fit) << outcome.error;
  const auto& fit = *outcome.fit;
  EXPECT_NEAR(fit.discharge_coefficient.value / true_c, 1.0, 1e-8);
  EXPECT_NEAR(fit.empty_annulus_coefficient.value / true_k, 1.0, 1e-8);
  EXPECT_EQ(fit.points, 6u);
  EXPECT_EQ(fit.degrees_of_freedom, 4u);
  EXPECT_FALSE(fit.weighted);
  EXPECT_NEAR(fit.r_squared, 1.0, 1e-12);
  ASSERT_EQ(fit.residuals_kg_s.size(), 6u);
  for (const double residual_kg_s : fit.residuals_kg_s) EXPECT_NEAR(residual_kg_s, 0.0, 1e-12);
  EXPECT_NEAR(fit.sum_squared_residuals_kg2_s2, 0.0, 1e-20);
  EXPECT_LT(fit.discharge_coefficient.standard_error, 1e-8);
  EXPECT_TRUE(outcome.error.empty());
}

// The start is derived from the data, so coefficients far from the published C ~ 1, k ~ 1.5 are
// found as well.
TEST(BeverlooFit, RecoversCoefficientsFarFromThePublishedOnes) {
  for (const auto& [c, k] : {std::pair{0.3, 2.6}, std::pair{1.7, -0.5}, std::pair{1.0, 0.0}}) {
    const auto outcome = fit_beverloo_slot(exact_points(c, k), setup);
    ASSERT_TRUE(outcome.fit) << outcome.error;
    EXPECT_NEAR(outcome.fit->discharge_coefficient.value / c, 1.0, 1e-8);
    EXPECT_NEAR(outcome.fit->empty_annulus_coefficient.value, k, 1e-8);
  }
}

TEST(BeverlooFit, WeightsOnlyWhenEveryPointHasAPositiveStandardError) {
  std::vector<BeverlooPoint> points = exact_points(true_c, true_k);
  for (auto& point : points) point.rate_standard_error_kg_s = 0.02 * point.rate_kg_s;
  const auto weighted = fit_beverloo_slot(points, setup);
  ASSERT_TRUE(weighted.fit) << weighted.error;
  EXPECT_TRUE(weighted.fit->weighted);
  EXPECT_NEAR(weighted.fit->discharge_coefficient.value / true_c, 1.0, 1e-8);

  points[2].rate_standard_error_kg_s = 0.0;
  const auto unweighted = fit_beverloo_slot(points, setup);
  ASSERT_TRUE(unweighted.fit) << unweighted.error;
  EXPECT_FALSE(unweighted.fit->weighted);
}

// The honest test of the intervals: over many noisy sweeps, the 95% intervals must hold the true
// coefficients about 95% of the time.
struct Coverage {
  double discharge_coefficient = 0;
  double empty_annulus_coefficient = 0;
};

Coverage coverage_over_noisy_sweeps(bool relative_noise_with_weights) {
  constexpr int sweeps = 500;
  constexpr double noise_fraction = 0.02;
  std::mt19937_64 engine(20240611);
  const std::vector<BeverlooPoint> truth = exact_points(true_c, true_k);
  double mean_rate_kg_s = 0.0;
  for (const auto& point : truth)
    mean_rate_kg_s += point.rate_kg_s / static_cast<double>(truth.size());

  int c_inside = 0;
  int k_inside = 0;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    std::vector<BeverlooPoint> noisy = truth;
    for (auto& point : noisy) {
      const double sigma_kg_s =
          noise_fraction * (relative_noise_with_weights ? point.rate_kg_s : mean_rate_kg_s);
      point.rate_kg_s += sigma_kg_s * standard_normal(engine);
      if (relative_noise_with_weights) point.rate_standard_error_kg_s = sigma_kg_s;
    }
    const auto outcome = fit_beverloo_slot(noisy, setup);
    EXPECT_TRUE(outcome.fit) << outcome.error;
    if (!outcome.fit) continue;
    EXPECT_EQ(outcome.fit->weighted, relative_noise_with_weights);
    c_inside += inside(outcome.fit->discharge_coefficient, true_c);
    k_inside += inside(outcome.fit->empty_annulus_coefficient, true_k);
  }
  return {static_cast<double>(c_inside) / sweeps, static_cast<double>(k_inside) / sweeps};
}

TEST(BeverlooFit, ConfidenceIntervalsCoverTheTruthWithWeightedRelativeNoise) {
  const Coverage coverage = coverage_over_noisy_sweeps(true);
  EXPECT_GE(coverage.discharge_coefficient, 0.88);
  EXPECT_LE(coverage.discharge_coefficient, 0.99);
  EXPECT_GE(coverage.empty_annulus_coefficient, 0.88);
  EXPECT_LE(coverage.empty_annulus_coefficient, 0.99);
}

TEST(BeverlooFit, ConfidenceIntervalsCoverTheTruthWithUnweightedConstantNoise) {
  const Coverage coverage = coverage_over_noisy_sweeps(false);
  EXPECT_GE(coverage.discharge_coefficient, 0.88);
  EXPECT_LE(coverage.discharge_coefficient, 0.99);
  EXPECT_GE(coverage.empty_annulus_coefficient, 0.88);
  EXPECT_LE(coverage.empty_annulus_coefficient, 0.99);
}

void expect_refused(const std::vector<BeverlooPoint>& points, const std::string& message_part) {
  const auto outcome = fit_beverloo_slot(points, setup);
  EXPECT_FALSE(outcome.fit);
  EXPECT_NE(outcome.error.find(message_part), std::string::npos) << outcome.error;
}

TEST(BeverlooFit, RefusesTwoPoints) {
  std::vector<BeverlooPoint> points = exact_points(true_c, true_k);
  points.resize(2);
  expect_refused(points, "needs at least 3 points (2 fitted parameters + 1), got 2");
}

TEST(BeverlooFit, RefusesDuplicateWidths) {
  std::vector<BeverlooPoint> points = exact_points(true_c, true_k);
  points.resize(2);
  points.push_back(points[0]);
  points.push_back(points[1]);
  points[3].rate_kg_s *= 1.01;
  expect_refused(points, "needs at least 3 distinct outlet widths, got 2");
}

TEST(BeverlooFit, RefusesNonPositiveRates) {
  std::vector<BeverlooPoint> points = exact_points(true_c, true_k);
  points[1].rate_kg_s = -0.01;
  expect_refused(points, "point 1 has rate -0.01 kg/s; every rate must be finite and > 0");
  points[1].rate_kg_s = 0.0;
  expect_refused(points, "point 1 has rate 0 kg/s");
}

TEST(BeverlooFit, RefusesRatesThatFallWithWidth) {
  std::vector<BeverlooPoint> points = exact_points(true_c, true_k);
  for (std::size_t i = 0; i < points.size(); ++i)
    points[i].rate_kg_s = 0.1 / static_cast<double>(i + 1);
  expect_refused(points, "the rate does not grow with the outlet width");
}

// All but the narrowest width follow k = 5; the narrowest (4 d) barely flows, so the best fit
// places it below k d, where the law has no flow at all.
TEST(BeverlooFit, RefusesASolutionOutsideTheLawsDomain) {
  std::vector<BeverlooPoint> points = exact_points(true_c, 5.0);
  points[0].rate_kg_s = 1e-9;
  expect_refused(points, "outside the law's domain");
}

TEST(BeverlooFit, RefusesAnInvalidSetup) {
  SlotBeverlooSetup no_gravity = setup;
  no_gravity.gravity_m_s2 = 0.0;
  const auto outcome = fit_beverloo_slot(exact_points(true_c, true_k), no_gravity);
  EXPECT_FALSE(outcome.fit);
  EXPECT_NE(outcome.error.find("gravity must be finite and > 0"), std::string::npos)
      << outcome.error;
}

TEST(BeverlooSlotRate, IsZeroWhereTheOutletIsNarrowerThanTheAnnulus) {
  EXPECT_EQ(beverloo_slot_rate_kg_s(true_c, true_k, 1.0 * setup.particle_diameter_m, setup), 0.0);
  // 11.2 d outlet of the reference scene: 0.58 * 1500 * sqrt(9.81) * 5.6e-3 * (9.8 d)^1.5.
  const double open_width_m = 9.8 * setup.particle_diameter_m;
  EXPECT_NEAR(beverloo_slot_rate_kg_s(true_c, true_k, 11.2 * setup.particle_diameter_m, setup),
              0.58 * 1500 * std::sqrt(9.81) * 5.6e-3 * open_width_m * std::sqrt(open_width_m),
              1e-15);
}

}  // namespace

namespace {

// The free-exponent fit from the 3/2 fit of the same points, as fit_sweep calls it.
analysis::BeverlooFreeExponentFitOutcome fit_free_exponent(
    const std::vector<BeverlooPoint>& points) {
  return analysis::fit_beverloo_slot_free_exponent(points, setup, fit_beverloo_slot(points, setup));
}

// W = C rho_b sqrt(g) T d^(3/2 - n) (W_o - k d)^n, the free-exponent law, at the sweep's widths.
std::vector<BeverlooPoint> exact_points_with_exponent(double c, double k, double exponent) {
  const double d = setup.particle_diameter_m;
  std::vector<BeverlooPoint> points;
  for (const double width_m : sweep_widths_m()) {
    const double rate_kg_s = c * setup.bulk_density_kg_m3 * std::sqrt(setup.gravity_m_s2) *
                             setup.slot_thickness_m * std::pow(d, 1.5 - exponent) *
                             std::pow(width_m - k * d, exponent);
    points.push_back({width_m, rate_kg_s, std::nullopt});
  }
  return points;
}

TEST(BeverlooFreeExponentFit, GivesBackThreeHalvesAndTheFixedFitOnDataOfTheThreeHalvesLaw) {
  const auto free = fit_free_exponent(exact_points(true_c, true_k));
  ASSERT_TRUE(free.fit) << free.error;
  EXPECT_NEAR(free.fit->exponent.value, 1.5, 1e-8);
  EXPECT_NEAR(free.fit->discharge_coefficient.value, true_c, 1e-8);
  EXPECT_NEAR(free.fit->empty_annulus_coefficient.value, true_k, 1e-7);
  EXPECT_EQ(free.fit->degrees_of_freedom, sweep_widths_m().size() - 3);
}

TEST(BeverlooFreeExponentFit, RecoversAnotherExponentWhereTheFixedFitCannot) {
  const auto points = exact_points_with_exponent(0.7, 1.2, 2.0);
  const auto free = fit_free_exponent(points);
  ASSERT_TRUE(free.fit) << free.error;
  EXPECT_NEAR(free.fit->exponent.value, 2.0, 1e-7);
  EXPECT_NEAR(free.fit->discharge_coefficient.value, 0.7, 1e-7);
  EXPECT_NEAR(free.fit->empty_annulus_coefficient.value, 1.2, 1e-6);
  EXPECT_GT(free.fit->r_squared, 1 - 1e-12);
  const auto fixed = fit_beverloo_slot(points, setup);
  ASSERT_TRUE(fixed.fit) << fixed.error;
  EXPECT_LT(fixed.fit->r_squared, free.fit->r_squared);
}

TEST(BeverlooFreeExponentFit, ItsIntervalCoversThreeHalvesOnNoisyDataOfTheThreeHalvesLaw) {
  // 2% multiplicative noise on 400 seeded sweeps: a 95% interval covers n = 3/2 in 95% of them,
  // give or take the binomial scatter of 400 draws (1.1%) and the model's curvature over the
  // interval, which the linearised covariance ignores.
  constexpr int sweeps = 400;
  std::mt19937_64 engine(2026);
  int covered = 0;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    std::vector<BeverlooPoint> points = exact_points(true_c, true_k);
    for (BeverlooPoint& p : points) p.rate_kg_s *= 1 + 0.02 * standard_normal(engine);
    const auto free = fit_free_exponent(points);
    ASSERT_TRUE(free.fit) << free.error;
    covered += inside(free.fit->exponent, 1.5);
  }
  const double coverage = static_cast<double>(covered) / sweeps;
  EXPECT_GE(coverage, 0.91);
  EXPECT_LE(coverage, 0.99);
}

TEST(BeverlooFreeExponentFit, NeedsFourOutletWidths) {
  std::vector<BeverlooPoint> points = exact_points(true_c, true_k);
  points.resize(3);
  const auto free = fit_free_exponent(points);
  EXPECT_FALSE(free.fit);
  EXPECT_NE(free.error.find("at least 4 distinct outlet widths"), std::string::npos) << free.error;
}

}  // namespace
