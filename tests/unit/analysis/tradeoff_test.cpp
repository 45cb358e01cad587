// analysis::report_tradeoff on synthetic studies whose answers are known by construction.
#include "analysis/tradeoff.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/statistics.hpp"

namespace {

using ::testing::HasSubstr;

analysis::TradeoffSetting fraction(double f) {
  return {{"numerics.time_step_fraction", f}};
}

// Four settings of three replicates: a costly reference (10 s per run, rate 1.00 kg/s with a
// standard deviation of 0.01), a close and cheaper one (5 s, +0.5%), a dominated one (6 s, -4%)
// and a fast, biased one (2 s, -5%).
std::vector<analysis::TradeoffRun> study() {
  std::vector<analysis::TradeoffRun> runs;
  auto add = [&runs](double f, double wall, double mean, double spread) {
    for (double offset : {-spread, 0.0, spread})
      runs.push_back({fraction(f), mean + offset, wall, 1e6 / wall});
  };
  add(0.05, 10, 1.00, 0.01);
  add(0.1, 5, 1.005, 0.01);
  add(0.15, 6, 0.96, 0.01);
  add(0.4, 2, 0.95, 0.005);
  return runs;
}

TEST(Tradeoff, EachSettingsMeansIntervalDeviationAndSpeedup) {
  const std::vector<analysis::TradeoffRun> runs = study();
  const analysis::TradeoffReport report = analysis::report_tradeoff(runs);
  ASSERT_EQ(report.error, "");
  ASSERT_EQ(report.settings.size(), 4u);
  EXPECT_EQ(report.reference, 0u) << "the costliest setting is the default reference";
  const double t = analysis::student_t_quantile(0.975, 2);
  const auto& ref = report.settings[0];
  EXPECT_EQ(ref.replicates, 3u);
  EXPECT_NEAR(ref.mean_rate, 1.00, 1e-12);
  // Sample standard deviation of {0.99, 1.00, 1.01} is 0.01.
  ASSERT_TRUE(ref.rate_ci95_half_width.has_value());
  EXPECT_NEAR(*ref.rate_ci95_half_width, t * 0.01 / std::sqrt(3.0), 1e-12);
  EXPECT_EQ(ref.deviation, 0.0);
  EXPECT_EQ(ref.speedup, 1.0);
  const auto& fast = report.settings[3];
  EXPECT_NEAR(fast.deviation, -0.05, 1e-12);
  EXPECT_NEAR(fast.speedup, 5.0, 1e-12);
  EXPECT_NEAR(fast.mean_particle_steps_per_s, 5e5, 1e-6);
  ASSERT_TRUE(fast.deviation_ci95_half_width.has_value());
  EXPECT_NEAR(*fast.deviation_ci95_half_width,
              std::hypot(t * 0.005 / std::sqrt(3.0), t * 0.01 / std::sqrt(3.0)) / 1.00, 1e-12);
  EXPECT_FALSE(fast.within_noise) << "5% against an interval of 2.8%";
  EXPECT_TRUE(report.settings[1].within_noise);
}

// A loaded machine slows some runs: the wall-time speed-up then understates a setting's saving,
// while the work (wall time times throughput) does not depend on the load. Half the steps run
// on a machine twice as busy take as long as the reference's, yet count half the work.
TEST(Tradeoff, WorkSpeedupIsTheRatioOfParticleStepsWhateverTheLoad) {
  std::vector<analysis::TradeoffRun> runs;
  for (double rate : {0.99, 1.01}) {
    runs.push_back({fraction(0.1), rate, 10, 2e5});    // 2e6 particle-steps, quiet machine
    runs.push_back({fraction(0.2), rate, 8, 1.25e5});  // 1e6 particle-steps, loaded
  }
  const analysis::TradeoffReport report = analysis::report_tradeoff(runs);
  ASSERT_EQ(report.error, "");
  ASSERT_EQ(report.reference, 0u);
  EXPECT_NEAR(report.settings[0].mean_particle_steps, 2e6, 1e-6);
  EXPECT_NEAR(report.settings[1].mean_particle_steps, 1e6, 1e-6);
  EXPECT_NEAR(report.settings[1].speedup, 1.25, 1e-12);
  EXPECT_NEAR(report.settings[1].work_speedup, 2.0, 1e-12);
  EXPECT_EQ(report.settings[0].work_speedup, 1.0);
}

// The default reference is the setting that does the most work, even where load made a cheaper
// setting's runs take longer; among settings of about the same work, the longer wall time.
TEST(Tradeoff, DefaultReferenceIsTheMostWorkNotTheLongestWallTime) {
  std::vector<analysis::TradeoffRun> runs;
  for (double rate : {0.99, 1.01}) {
    runs.push_back({fraction(0.2), rate, 80, 1e6 / 80});  // 1e6 particle-steps, slowed by load
    runs.push_back({fraction(0.1), rate, 12, 2e6 / 12});  // 2e6, quiet machine
  }
  EXPECT_EQ(analysis::report_tradeoff(runs).reference, 1u);

  std::vector<analysis::TradeoffRun> skins;
  for (double rate : {0.99, 1.01}) {
    skins.push_back({fraction(0.2), rate, 10, 1.00e6 / 10});
    skins.push_back({fraction(0.3), rate, 12, 0.98e6 / 12});  // 2% less work: the same, but slower
  }
  EXPECT_EQ(analysis::report_tradeoff(skins).reference, 1u);
}

TEST(Tradeoff, ParetoFrontAndTheCheapestSettingWithinTheTolerance) {
  const std::vector<analysis::TradeoffRun> runs = study();
  const analysis::TradeoffReport report = analysis::report_tradeoff(runs);
  EXPECT_TRUE(report.settings[0].pareto);   // the closest
  EXPECT_TRUE(report.settings[1].pareto);   // close and cheaper
  EXPECT_FALSE(report.settings[2].pareto);  // setting 1 is cheaper and closer
  EXPECT_TRUE(report.settings[3].pareto);   // the cheapest
  ASSERT_TRUE(report.recommended.has_value());
  EXPECT_EQ(*report.recommended, 1u) << "2%: the 5 s setting at +0.5%";

  analysis::TradeoffOptions loose;
  loose.tolerance = 0.06;
  const analysis::TradeoffReport report_loose = analysis::report_tradeoff(runs, loose);
  ASSERT_TRUE(report_loose.recommended.has_value());
  EXPECT_EQ(*report_loose.recommended, 3u) << "6%: the fast setting";

  // The reference's interval, t(0.975, 2) 0.01 / sqrt(3) = 2.5% of its rate, is wider than 2%.
  ASSERT_EQ(report.notes.size(), 1u);
  EXPECT_THAT(report.notes[0], HasSubstr("+/- 2.48"));
  EXPECT_THAT(report.notes[0], HasSubstr("wider than the tolerance 2%"));
  EXPECT_TRUE(report_loose.notes.empty());

  analysis::TradeoffOptions exact;
  exact.tolerance = 0;
  EXPECT_EQ(analysis::report_tradeoff(runs, exact).recommended, std::optional<std::size_t>(0));
}

TEST(Tradeoff, AnExplicitReferenceIsUsedAndOneOutsideTheStudyRefused) {
  const std::vector<analysis::TradeoffRun> runs = study();
  analysis::TradeoffOptions options;
  options.reference = 1;
  const analysis::TradeoffReport report = analysis::report_tradeoff(runs, options);
  EXPECT_EQ(report.reference, 1u);
  EXPECT_NEAR(report.settings[0].deviation, 1.00 / 1.005 - 1, 1e-12);
  options.reference = 4;
  const analysis::TradeoffReport refused = analysis::report_tradeoff(runs, options);
  EXPECT_TRUE(refused.settings.empty());
  EXPECT_THAT(refused.error,
              HasSubstr("reference setting 4 does not exist; the study has 4 settings"));
}

TEST(Tradeoff, SingleRunsHaveNoIntervalAndAreNeverWithinNoise) {
  const std::vector<analysis::TradeoffRun> runs = {{fraction(0.1), 1.0, 4, 1e6},
                                                   {fraction(0.2), 1.001, 2, 2e6}};
  const analysis::TradeoffReport report = analysis::report_tradeoff(runs);
  ASSERT_EQ(report.settings.size(), 2u);
  EXPECT_FALSE(report.settings[1].rate_ci95_half_width.has_value());
  EXPECT_FALSE(report.settings[1].deviation_ci95_half_width.has_value());
  EXPECT_FALSE(report.settings[1].within_noise);
  EXPECT_EQ(report.recommended, std::optional<std::size_t>(1));
}

// A slab twice as thick, with twice the particles, discharges twice the mass per second: the
// same rate per unit thickness, hence no deviation. Without the thickness among the settings the
// rates themselves are compared.
TEST(Tradeoff, AStudyOfTheThicknessComparesTheRatePerUnitThickness) {
  const auto slab = [](double thickness_m) {
    return analysis::TradeoffSetting{{"hopper.thickness_m", thickness_m}};
  };
  const std::vector<analysis::TradeoffRun> runs = {{slab(0.005), 0.099, 10, 1e6},
                                                   {slab(0.005), 0.101, 10, 1e6},
                                                   {slab(0.01), 0.198, 20, 1e6},
                                                   {slab(0.01), 0.202, 20, 1e6}};
  const analysis::TradeoffReport report = analysis::report_tradeoff(runs);
  ASSERT_EQ(report.error, "");
  EXPECT_TRUE(report.per_unit_thickness);
  EXPECT_STREQ(report.rate_unit, "kg/(s m)");
  EXPECT_EQ(report.reference, 1u);
  EXPECT_NEAR(report.settings[0].mean_rate, 20.0, 1e-12);  // 0.1 kg/s over 5 mm
  EXPECT_NEAR(report.settings[1].mean_rate, 20.0, 1e-12);
  EXPECT_NEAR(report.settings[0].deviation, 0.0, 1e-12);
  // 19.8 and 20.2 kg/(s m): a standard error of 0.2 kg/(s m).
  EXPECT_NEAR(*report.settings[0].rate_ci95_half_width,
              analysis::student_t_quantile(0.975, 1) * 0.2, 1e-9);
  const analysis::TradeoffReport plain = analysis::report_tradeoff(study());
  EXPECT_FALSE(plain.per_unit_thickness);
  EXPECT_STREQ(plain.rate_unit, "kg/s");
}

// A steady window is a reading of the same runs: seed by seed, the window's runs are the
// reference's. Their rates scatter by 2% across seeds, yet each seed reads 0.001 kg/s (1%) higher
// over the other window, so the paired interval is zero wide and the 1% is resolved, while the
// unpaired one (about 5%) would call it noise. A setting that changes the run is not paired.
TEST(Tradeoff, AWindowIsPairedWithTheReferenceSeedBySeed) {
  const auto window = [](double start) {
    return analysis::TradeoffSetting{{"numerics.time_step_fraction", 0.2},
                                     {"discharge.steady_window_start", start}};
  };
  const analysis::TradeoffSetting finer{{"numerics.time_step_fraction", 0.1},
                                        {"discharge.steady_window_start", 0.2}};
  std::vector<analysis::TradeoffRun> runs;
  const double rates[] = {0.098, 0.100, 0.102};
  for (std::int64_t seed = 1; seed <= 3; ++seed) {
    const double rate = rates[seed - 1];
    runs.push_back({window(0.2), rate, 10, 1e6, seed});
    runs.push_back({window(0.4), rate + 0.001, 7, 1e6, seed});  // the same run on a quieter machine
    runs.push_back({finer, rate + 0.001, 20, 1e6, seed});
  }
  analysis::TradeoffOptions options;
  options.reference = 0;
  const analysis::TradeoffReport report = analysis::report_tradeoff(runs, options);
  ASSERT_EQ(report.error, "");
  const auto& paired = report.settings[1];
  EXPECT_TRUE(paired.paired);
  EXPECT_NEAR(paired.deviation, 0.01, 1e-12);
  ASSERT_TRUE(paired.deviation_ci95_half_width.has_value());
  EXPECT_NEAR(*paired.deviation_ci95_half_width, 0.0, 1e-9);
  EXPECT_FALSE(paired.within_noise);
  // The same runs cost the same: the quieter machine's 7 s buy nothing, so the reference stays
  // the cheapest within the tolerance, and it dominates the window on the Pareto front.
  EXPECT_EQ(paired.cost_s, 10.0);
  EXPECT_EQ(paired.speedup, 1.0);
  EXPECT_EQ(paired.work_speedup, 1.0);
  EXPECT_EQ(report.recommended, std::optional<std::size_t>(0));
  EXPECT_FALSE(paired.pareto);
  const auto& unpaired = report.settings[2];
  EXPECT_FALSE(unpaired.paired);
  EXPECT_NEAR(unpaired.deviation, 0.01, 1e-12);
  EXPECT_GT(*unpaired.deviation_ci95_half_width, 0.04);
  EXPECT_TRUE(unpaired.within_noise);

  // Without the reference's seeds there is nothing to pair with.
  std::vector<analysis::TradeoffRun> other_seeds = runs;
  for (auto& run : other_seeds) {
    if (run.setting == window(0.4)) run.seed += 10;
  }
  EXPECT_FALSE(analysis::report_tradeoff(other_seeds, options).settings[1].paired);
}

// A run that jammed has a rate, that of the flow before the arch formed: the report counts such
// runs per setting with how far the earliest got, and says so of the reference.
TEST(Tradeoff, JammedRunsAreCountedWithHowFarTheEarliestGot) {
  std::vector<analysis::TradeoffRun> runs = study();
  const double fractions[] = {0.5, 0.12, 0.79};
  int next = 0;
  for (analysis::TradeoffRun& run : runs) {
    if (run.setting == fraction(0.1)) run.jammed_at_fraction = fractions[next++];
  }
  runs[0].jammed_at_fraction = 0.797;
  const analysis::TradeoffReport report = analysis::report_tradeoff(runs);
  ASSERT_EQ(report.error, "");
  EXPECT_EQ(report.settings[1].jammed_runs, 3u);
  EXPECT_EQ(report.settings[1].earliest_jam_fraction, std::optional<double>(0.12));
  EXPECT_EQ(report.settings[0].jammed_runs, 1u);
  EXPECT_EQ(report.settings[2].jammed_runs, 0u);
  EXPECT_FALSE(report.settings[2].earliest_jam_fraction.has_value());
  EXPECT_THAT(report.notes,
              ::testing::Contains(HasSubstr(
                  "1 of the reference's 3 runs jammed, the earliest with 79.7% of the fill")));
}

TEST(Tradeoff, EmptyStudiesAndRunsWithoutARateAreRefused) {
  EXPECT_THAT(analysis::report_tradeoff({}).error, HasSubstr("no runs"));
  const std::vector<analysis::TradeoffRun> runs = {{fraction(0.1), 0.0, 4, 1e6}};
  EXPECT_THAT(analysis::report_tradeoff(runs).error, HasSubstr("both must be > 0"));
  analysis::TradeoffOptions negative;
  negative.tolerance = -0.01;
  EXPECT_THAT(analysis::report_tradeoff(study(), negative).error, HasSubstr("tolerance"));
}

}  // namespace
