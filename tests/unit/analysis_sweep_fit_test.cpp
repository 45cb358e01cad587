// analysis::fit_sweep: runs grouped into series, replicates averaged, each fit fed the right
// series. Synthetic runs follow the laws exactly, so the fits must give back their constants to
// the solver's convergence tolerance.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/sweep_fit.hpp"

namespace {

using ::testing::HasSubstr;

constexpr double kD = 0.002, kT = 0.005, kG = 9.81, kRho = 1500;

analysis::SweepRun run(double bond, double width, double angle, double rate) {
  return {bond, width, angle, rate, kRho, kD, kT, kG};
}

double law_rate(double c, double k, double width) {
  return c * kRho * std::sqrt(kG) * kT * std::pow(width - k * kD, 1.5);
}

TEST(SweepFit, OutletSeriesPerBondGiveCAndKAndTheirCoefficientsGiveCOfBo) {
  const double k = 1.4;
  std::vector<analysis::SweepRun> runs;
  for (double bond : {0.0, 1.0, 3.0, 6.0}) {
    const double c = 1.0 * std::exp(-bond / 4.0);
    for (double width : {0.010, 0.012, 0.014, 0.016}) {
      // Two replicates straddling the law: their mean is the law's rate.
      runs.push_back(run(bond, width, 90, law_rate(c, k, width) * 1.01));
      runs.push_back(run(bond, width, 90, law_rate(c, k, width) * 0.99));
    }
  }
  const analysis::SweepFit fit = analysis::fit_sweep(runs);
  ASSERT_EQ(fit.outlet_series.size(), 4u);
  for (const auto& series : fit.outlet_series) {
    ASSERT_TRUE(series.beverloo.fit) << series.beverloo.error;
    EXPECT_NEAR(series.beverloo.fit->empty_annulus_coefficient.value, k, 1e-6);
    EXPECT_NEAR(series.beverloo.fit->discharge_coefficient.value, std::exp(-series.bond_number / 4), 1e-6);
    EXPECT_THAT(series.replicates, ::testing::Each(2));
    ASSERT_TRUE(series.points[0].rate_standard_error_kg_s.has_value());
  }
  ASSERT_TRUE(fit.dry_empty_annulus_coefficient.has_value());
  EXPECT_NEAR(*fit.dry_empty_annulus_coefficient, k, 1e-6);
  ASSERT_TRUE(fit.coefficient_vs_bond.has_value());
  const auto& outcome = *fit.coefficient_vs_bond;
  ASSERT_TRUE(outcome.selected.has_value());
  EXPECT_EQ(outcome.candidates[*outcome.selected].form, analysis::CoefficientBondForm::exponential);
  EXPECT_NEAR(outcome.candidates[*outcome.selected].fit->bond_parameter.value, 4.0, 1e-3);
  EXPECT_TRUE(fit.angle_series.empty());
  EXPECT_THAT(fit.notes, ::testing::ElementsAre(HasSubstr("no critical angle")));
}

TEST(SweepFit, AngleSeriesPerBondGiveTheCriticalAngle) {
  std::vector<analysis::SweepRun> runs;
  for (double angle : {20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0}) {
    // Flat at 0.05 kg/s above 40 degrees, rising 2% of it per degree below.
    const double rate = 0.05 * (1 + 0.02 * std::max(0.0, 40.0 - angle));
    runs.push_back(run(0, 0.02, angle, rate));
  }
  const analysis::SweepFit fit = analysis::fit_sweep(runs);
  ASSERT_EQ(fit.angle_series.size(), 1u);
  ASSERT_TRUE(fit.angle_series[0].critical_angle.estimate) << fit.angle_series[0].critical_angle.error;
  // Threshold 10% above the plateau: 40 - 0.10 / 0.02 = 35 degrees, on the rising line.
  EXPECT_NEAR(fit.angle_series[0].critical_angle.estimate->critical_angle_deg, 35.0, 1e-9);
  EXPECT_TRUE(fit.outlet_series.empty());
}

TEST(SweepFit, TwoBondNumbersGiveCPerBondButNoCOfBo) {
  std::vector<analysis::SweepRun> runs;
  for (double bond : {0.0, 3.0}) {
    for (double width : {0.010, 0.012, 0.014}) runs.push_back(run(bond, width, 90, law_rate(0.9, 1.5, width)));
  }
  const analysis::SweepFit fit = analysis::fit_sweep(runs);
  EXPECT_EQ(fit.outlet_series.size(), 2u);
  EXPECT_FALSE(fit.coefficient_vs_bond.has_value());
  EXPECT_THAT(fit.notes, ::testing::Contains(HasSubstr("3 or more Bond numbers; this sweep gives 2")));
}

}  // namespace
