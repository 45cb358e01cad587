// analysis::fit_sweep: runs grouped into series, replicates averaged, each fit fed the right
// series. Synthetic runs follow the laws exactly, so the fits must give back their constants to
// the solver's convergence tolerance.
#include "analysis/sweep_fit.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "synthetic_runs.hpp"

namespace {

using ::testing::HasSubstr;

using synthetic::run;

constexpr auto* law_rate = &synthetic::beverloo_rate_kg_s;

TEST(SweepFit, JammedRunsAreLeftOutUnlessIncludedAndCountedPerSeries) {
  const double c = 0.6, k = 1.4;
  std::vector<analysis::SweepRun> flowing;
  for (double width : {0.010, 0.012, 0.014, 0.016}) {
    flowing.push_back(run(0, width, 90, law_rate(c, k, width) * 1.01));
    flowing.push_back(run(0, width, 90, law_rate(c, k, width) * 0.99));
  }
  std::vector<analysis::SweepRun> runs = flowing;
  for (int replicate = 0; replicate < 2; ++replicate) {
    analysis::SweepRun jammed = run(0, 0.012, 90, law_rate(c, k, 0.012) * 0.5);
    jammed.jammed = true;
    runs.push_back(jammed);
  }

  const analysis::SweepFit left_out = analysis::fit_sweep(runs);
  const analysis::SweepFit without = analysis::fit_sweep(flowing);
  EXPECT_EQ(left_out.jammed, analysis::JammedRuns::excluded);
  EXPECT_EQ(left_out.jammed_runs, 2);
  EXPECT_EQ(left_out.fitted_runs, 8u);
  ASSERT_EQ(left_out.outlet_series.size(), 1u);
  EXPECT_EQ(left_out.outlet_series[0].jammed_runs, 2);
  EXPECT_THAT(left_out.outlet_series[0].replicates, ::testing::Each(2));
  ASSERT_TRUE(left_out.outlet_series[0].beverloo.fit && without.outlet_series[0].beverloo.fit);
  EXPECT_EQ(left_out.outlet_series[0].beverloo.fit->discharge_coefficient.value,
            without.outlet_series[0].beverloo.fit->discharge_coefficient.value);
  EXPECT_NEAR(left_out.outlet_series[0].beverloo.fit->discharge_coefficient.value, c, 1e-6);
  EXPECT_THAT(left_out.notes, ::testing::Contains(HasSubstr("2 jammed runs are left out")));
  EXPECT_THAT(without.notes, ::testing::Not(::testing::Contains(HasSubstr("jammed"))));

  const analysis::SweepFit included =
      analysis::fit_sweep(runs, std::nullopt, {}, analysis::JammedRuns::included);
  EXPECT_EQ(included.jammed_runs, 2);
  EXPECT_EQ(included.fitted_runs, 10u);
  ASSERT_EQ(included.outlet_series.size(), 1u);
  EXPECT_EQ(included.outlet_series[0].jammed_runs, 2);
  EXPECT_EQ(included.outlet_series[0].replicates[1], 4);
  // The jammed runs' half rates pull the 12 mm point a quarter below the law.
  EXPECT_NEAR(included.outlet_series[0].points[1].rate_kg_s, 0.75 * law_rate(c, k, 0.012), 1e-12);
  EXPECT_THAT(included.notes, ::testing::Not(::testing::Contains(HasSubstr("jammed"))));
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
    EXPECT_NEAR(series.beverloo.fit->discharge_coefficient.value, std::exp(-series.bond_number / 4),
                1e-6);
    EXPECT_THAT(series.replicates, ::testing::Each(2));
    ASSERT_TRUE(series.points[0].rate_standard_error_kg_s.has_value());
  }
  ASSERT_TRUE(fit.dry_empty_annulus_coefficient().has_value());
  EXPECT_NEAR(*fit.dry_empty_annulus_coefficient(), k, 1e-6);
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
  ASSERT_TRUE(fit.angle_series[0].critical_angle.estimate)
      << fit.angle_series[0].critical_angle.error;
  // Threshold 10% above the plateau: 40 - 0.10 / 0.02 = 35 degrees, on the rising line.
  EXPECT_NEAR(fit.angle_series[0].critical_angle.estimate->critical_angle_deg, 35.0, 1e-9);
  // The broken line through the runs is the rate's own form: its breakpoint is the knee.
  ASSERT_TRUE(fit.angle_series[0].broken_line.estimate) << fit.angle_series[0].broken_line.error;
  EXPECT_NEAR(fit.angle_series[0].broken_line.estimate->critical_angle_deg, 40.0, 1e-9);
  EXPECT_TRUE(fit.outlet_series.empty());
}

// A rate flat at 0.05 kg/s above `knee_deg`, rising 2% of it per degree below: with the 10%
// threshold theta_c = knee - 5 exactly when the knee is a sampled angle.
analysis::SweepRun knee_run(double angle, double knee_deg, std::int64_t seed) {
  analysis::SweepRun r = run(0, 0.02, angle, 0.05 * (1 + 0.02 * std::max(0.0, knee_deg - angle)));
  r.seed = seed;
  return r;
}

// Each seed's theta_c alone, and the t interval of their mean: three seeds with knees at 40, 50
// and 60 degrees give 35, 45 and 55, s = 10 degrees, half-width t(0.975, 2) 10 / sqrt(3). A fourth
// seed that did not run every angle is left out of the spread.
TEST(SweepFit, CriticalAngleSpreadOverTheSeedsThatRanEveryAngle) {
  std::vector<analysis::SweepRun> runs;
  const std::vector<double> angles = {20, 30, 40, 50, 60, 70, 80, 90};
  const std::vector<std::pair<std::int64_t, double>> knees = {{3, 60}, {1, 40}, {2, 50}};
  for (const auto& [seed, knee] : knees) {
    for (double angle : angles) runs.push_back(knee_run(angle, knee, seed));
  }
  runs.push_back(knee_run(90, 40, 4));
  const analysis::SweepFit fit = analysis::fit_sweep(runs);
  ASSERT_EQ(fit.angle_series.size(), 1u);
  const analysis::AngleSeriesFit& series = fit.angle_series[0];
  ASSERT_TRUE(series.critical_angle.estimate) << series.critical_angle.error;
  EXPECT_EQ(series.spread_error, "");
  ASSERT_EQ(series.critical_angle_per_seed_deg.size(), 3u);  // by seed: 1, 2, 3
  EXPECT_NEAR(series.critical_angle_per_seed_deg[0], 35, 1e-9);
  EXPECT_NEAR(series.critical_angle_per_seed_deg[1], 45, 1e-9);
  EXPECT_NEAR(series.critical_angle_per_seed_deg[2], 55, 1e-9);
  ASSERT_TRUE(series.critical_angle_per_seed_mean_deg && series.critical_angle_ci95_half_width_deg);
  EXPECT_NEAR(*series.critical_angle_per_seed_mean_deg, 45, 1e-9);
  EXPECT_NEAR(*series.critical_angle_ci95_half_width_deg, 4.302652729911275 * 10 / std::sqrt(3.0),
              1e-9);
  // The mean rates cross the threshold elsewhere: between 40 degrees (0.05 (1 + (0.2 + 0.4) / 3))
  // and 50 (0.05 (1 + 0.2 / 3)), at 47.5.
  EXPECT_NEAR(series.critical_angle.estimate->critical_angle_deg, 47.5, 1e-9);
}

// Without two seeds that each give theta_c there is no spread, and the fit says why.
TEST(SweepFit, CriticalAngleSpreadNeedsTwoSeedsThatEachGiveAnAngle) {
  std::vector<analysis::SweepRun> one_seed;
  for (double angle : {20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0})
    one_seed.push_back(knee_run(angle, 40, 1));
  const analysis::SweepFit single = analysis::fit_sweep(one_seed);
  ASSERT_EQ(single.angle_series.size(), 1u);
  EXPECT_TRUE(single.angle_series[0].critical_angle.estimate);
  EXPECT_FALSE(single.angle_series[0].critical_angle_ci95_half_width_deg);
  EXPECT_FALSE(single.angle_series[0].critical_angle_per_seed_mean_deg);
  EXPECT_THAT(single.angle_series[0].spread_error,
              HasSubstr("2 or more seeds that ran all 8 angles; this series has 1"));

  // Seed 2 is flat at every angle: alone it never rises above its plateau.
  std::vector<analysis::SweepRun> runs = one_seed;
  for (double angle : {20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0})
    runs.push_back(knee_run(angle, 0, 2));
  const analysis::SweepFit fit = analysis::fit_sweep(runs);
  ASSERT_EQ(fit.angle_series.size(), 1u);
  EXPECT_TRUE(fit.angle_series[0].critical_angle.estimate);
  EXPECT_TRUE(fit.angle_series[0].critical_angle_per_seed_deg.empty());
  EXPECT_FALSE(fit.angle_series[0].critical_angle_ci95_half_width_deg);
  EXPECT_THAT(fit.angle_series[0].spread_error, HasSubstr("seed 2 alone gives no critical angle"));
}

TEST(SweepFit, TwoBondNumbersGiveCPerBondButNoCOfBo) {
  std::vector<analysis::SweepRun> runs;
  for (double bond : {0.0, 3.0}) {
    for (double width : {0.010, 0.012, 0.014})
      runs.push_back(run(bond, width, 90, law_rate(0.9, 1.5, width)));
  }
  const analysis::SweepFit fit = analysis::fit_sweep(runs);
  EXPECT_EQ(fit.outlet_series.size(), 2u);
  EXPECT_FALSE(fit.coefficient_vs_bond.has_value());
  EXPECT_THAT(fit.notes,
              ::testing::Contains(HasSubstr("3 or more Bond numbers; this sweep gives 2")));
}

}  // namespace

namespace {

analysis::SweepRun wet_run(double content, double width, double rate) {
  analysis::SweepRun r = run(3.5, width, 90, rate);
  r.liquid_content = content;
  return r;
}

// Rates on an exact line in ln(V/V_p), two replicates 1% either side: the slope comes back, the
// points are the replicate means with their standard errors, and the interval holds the slope.
TEST(SweepFit, ContentSeriesGivesTheSlopeOfRateOnLnContent) {
  const double intercept = 0.07, slope = -0.002;
  std::vector<analysis::SweepRun> runs;
  for (double content : {0.001, 0.005, 0.01, 0.02, 0.05}) {
    const double rate = intercept + slope * std::log(content);
    runs.push_back(wet_run(content, 0.025, rate * 1.01));
    runs.push_back(wet_run(content, 0.025, rate * 0.99));
  }
  const analysis::SweepFit fit = analysis::fit_sweep(runs);
  ASSERT_EQ(fit.content_series.size(), 1u);
  const auto& series = fit.content_series.front();
  EXPECT_EQ(series.bond_number, 3.5);
  EXPECT_EQ(series.outlet_width_m, 0.025);
  ASSERT_EQ(series.points.size(), 5u);
  EXPECT_NEAR(series.points[0].rate_kg_s, intercept + slope * std::log(0.001), 1e-12);
  EXPECT_EQ(series.points[0].replicates, 2);
  ASSERT_TRUE(series.points[0].rate_standard_error_kg_s.has_value());
  // Two runs at r(1 +- 0.01): standard deviation 0.01 r sqrt(2), over sqrt(2).
  EXPECT_NEAR(*series.points[0].rate_standard_error_kg_s, 0.01 * series.points[0].rate_kg_s, 1e-12);
  ASSERT_TRUE(series.slope_kg_s_per_ln_content.has_value()) << series.error;
  const auto& b = *series.slope_kg_s_per_ln_content;
  // The +-1% replicates scale with the rate, so the least-squares slope is the line's exactly.
  EXPECT_NEAR(b.value, slope, 1e-12);
  EXPECT_LT(b.ci95_lower, slope);
  EXPECT_GT(b.ci95_upper, slope);
  EXPECT_LT(b.ci95_upper, 0) << "a 1% scatter resolves this fall";
  EXPECT_NEAR(series.intercept_kg_s, intercept, 1e-12);
}

// Outlet series of different contents are fitted apart, not averaged together; dry runs are
// never a content series.
TEST(SweepFit, OutletSeriesOfEachContentFittedApart) {
  std::vector<analysis::SweepRun> runs;
  for (double width : {0.010, 0.012, 0.014}) {
    runs.push_back(run(0, width, 90, law_rate(1.0, 1.4, width)));
    runs.push_back(wet_run(0.01, width, law_rate(0.8, 1.4, width)));
    runs.push_back(wet_run(0.05, width, law_rate(0.6, 1.4, width)));
  }
  const analysis::SweepFit fit = analysis::fit_sweep(runs);
  ASSERT_EQ(fit.outlet_series.size(), 3u);
  for (const auto& series : fit.outlet_series) {
    ASSERT_TRUE(series.beverloo.fit) << series.beverloo.error;
    const double expected_c = series.bond_number == 0         ? 1.0
                              : series.liquid_content == 0.01 ? 0.8
                                                              : 0.6;
    EXPECT_NEAR(series.beverloo.fit->discharge_coefficient.value, expected_c, 1e-6);
  }
  EXPECT_TRUE(fit.content_series.empty()) << "two wet contents are not a series";
}

}  // namespace
