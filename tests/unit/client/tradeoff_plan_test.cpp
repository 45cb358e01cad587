// The plan of a speed-accuracy study (hopper tradeoff): one knob at a time around the scene's
// values, the most accurate setting last, every setting for seeds K..K+N-1 as a list sweep that the
// server's expansion accepts.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/tradeoff.hpp"
#include "minimal_scene.hpp"
#include "tradeoff_command.hpp"
#include "wire/scene_codec.hpp"
#include "wire/sweep_expansion.hpp"

namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

dem::Scene minimal_scene() {
  const dem::SceneParseResult parsed = dem::parse_scene(hopper_test::minimal_scene_keys());
  EXPECT_TRUE(parsed.scene.has_value());
  return *parsed.scene;
}

hopper::v1::Scene wire_minimal_scene() {
  hopper::v1::Scene scene;
  EXPECT_TRUE(wire::scene_from_keys(hopper_test::minimal_scene_keys(), scene).empty());
  return scene;
}

// The plan's sweep on the minimal scene, expanded by the server's rules.
wire::SweepExpansion expand(const hopper::TradeoffPlan& plan) {
  return wire::expand_sweep(hopper::tradeoff_sweep(plan, wire_minimal_scene(), "study"), {});
}

TEST(TradeoffPlan, DefaultKnobsVaryOneAtATimeAndEndWithTheMostAccurate) {
  const dem::Scene base = minimal_scene();
  const double skin = base.numerics.neighbor_skin_m;
  const hopper::TradeoffPlan plan = hopper::plan_tradeoff(base, {}, 3);
  ASSERT_THAT(plan.errors, ::testing::IsEmpty());
  ASSERT_EQ(plan.knobs.size(), 3u);
  EXPECT_EQ(plan.knobs[0].key, "numerics.time_step_fraction");
  EXPECT_EQ(plan.knobs[1].key, "material.youngs_modulus_pa");
  EXPECT_EQ(plan.knobs[2].key, "numerics.neighbor_skin_m");
  EXPECT_THAT(plan.knobs[0].values, ElementsAre(0.1, 0.2, 0.4));  // the Hertz cap is 0.4
  EXPECT_THAT(plan.knobs[1].values, ElementsAre(1e7, 5e7, 2.5e8));
  ASSERT_EQ(plan.settings.size(), 8u);
  EXPECT_EQ(plan.settings.front(), (std::vector<double>{0.2, 5e7, skin}));
  EXPECT_EQ(plan.settings[1], (std::vector<double>{0.1, 5e7, skin}));
  // The skin changes only the cost: the most accurate setting keeps the scene's.
  EXPECT_EQ(plan.settings.back(), (std::vector<double>{0.1, 2.5e8, skin}));
  EXPECT_TRUE(plan.most_accurate_last);
}

TEST(TradeoffPlan, TheSweepIsAListOfEverySettingForEverySeedThatTheServerAccepts) {
  const dem::Scene base = minimal_scene();
  std::string error;
  const auto knob = hopper::parse_tradeoff_knob("particles.count=50,100", error);
  ASSERT_TRUE(knob.has_value()) << error;
  const hopper::TradeoffPlan plan = hopper::plan_tradeoff(base, {*knob}, 2);
  ASSERT_EQ(plan.settings.size(), 2u);  // the scene's own 100 is also the most accurate
  const hopper::v1::SweepSpec spec = hopper::tradeoff_sweep(plan, wire_minimal_scene(), "study");
  EXPECT_EQ(spec.combination(), hopper::v1::LIST);
  const wire::SweepExpansion expansion = wire::expand_sweep(spec, {});
  ASSERT_THAT(expansion.errors, ::testing::IsEmpty());
  ASSERT_EQ(expansion.jobs.size(), 4u);
  EXPECT_EQ(expansion.jobs[0].resolved.particles.count, 100);
  EXPECT_EQ(expansion.jobs[0].resolved.seed, 1);
  EXPECT_EQ(expansion.jobs[1].resolved.seed, 2);
  EXPECT_EQ(expansion.jobs[3].resolved.particles.count, 50);
  EXPECT_EQ(expansion.jobs[3].parameters.back(), (std::pair<std::string, double>{"seed", 2}));
}

// Fresh replicates for a study already run: the same settings with seeds from --first-seed on.
TEST(TradeoffPlan, FirstSeedShiftsEverySettingsReplicates) {
  std::string error;
  const auto knob = hopper::parse_tradeoff_knob("numerics.time_step_fraction=0.1", error);
  ASSERT_TRUE(knob.has_value()) << error;
  const hopper::TradeoffPlan plan = hopper::plan_tradeoff(minimal_scene(), {*knob}, 3, 7);
  ASSERT_EQ(plan.settings.size(), 2u);
  const wire::SweepExpansion expansion = expand(plan);
  ASSERT_THAT(expansion.errors, ::testing::IsEmpty());
  std::vector<std::int64_t> seeds;
  for (const auto& job : expansion.jobs) seeds.push_back(job.resolved.seed);
  EXPECT_THAT(seeds, ElementsAre(7, 8, 9, 7, 8, 9));
}

// Periodic against walled thickness as one study: --vary takes the names, the plan starts from
// the scene's own boundary (periodic) and the server's expansion makes both.
TEST(TradeoffPlan, ThicknessBoundaryIsAKnobGivenByName) {
  std::string error;
  const auto knob = hopper::parse_tradeoff_knob("hopper.thickness_boundary=walls", error);
  ASSERT_TRUE(knob.has_value()) << error;
  EXPECT_THAT(knob->values, ElementsAre(1.0));
  const hopper::TradeoffPlan plan = hopper::plan_tradeoff(minimal_scene(), {*knob}, 1);
  ASSERT_THAT(plan.errors, ::testing::IsEmpty());
  ASSERT_EQ(plan.settings.size(), 2u);
  EXPECT_EQ(plan.settings[0], std::vector<double>{0.0});
  EXPECT_EQ(plan.settings[1], std::vector<double>{1.0});
  EXPECT_FALSE(plan.most_accurate_last);  // walls are an alternative, not a finer setting
  const wire::SweepExpansion expansion = expand(plan);
  ASSERT_THAT(expansion.errors, ::testing::IsEmpty());
  ASSERT_EQ(expansion.jobs.size(), 2u);
  EXPECT_EQ(expansion.jobs[1].resolved.hopper.thickness_boundary, dem::ThicknessBoundary::walls);
  EXPECT_FALSE(hopper::parse_tradeoff_knob("hopper.thickness_boundary=walls,open", error));
  EXPECT_THAT(error, HasSubstr("'open' is not one of periodic, walls"));
}

// A thicker slab keeps the fill height: each setting's count scales with its thickness, as a
// column of its own that the sweep carries; a study that varies the count itself keeps it.
TEST(TradeoffPlan, ThicknessCarriesTheCountThatKeepsTheFillHeight) {
  std::string error;
  const auto thickness = hopper::parse_tradeoff_knob("hopper.thickness_m=0.0025,0.0075", error);
  ASSERT_TRUE(thickness.has_value()) << error;
  const hopper::TradeoffPlan plan = hopper::plan_tradeoff(minimal_scene(), {*thickness}, 1);
  ASSERT_THAT(plan.errors, ::testing::IsEmpty());
  ASSERT_EQ(plan.knobs.size(), 2u);
  EXPECT_EQ(plan.knobs[1].key, "particles.count");
  ASSERT_EQ(plan.settings.size(), 3u);  // the scene's 5 mm, 2.5 mm, and 7.5 mm, the thickest, last
  EXPECT_EQ(plan.settings[0], (std::vector<double>{0.005, 100}));
  EXPECT_EQ(plan.settings[1], (std::vector<double>{0.0025, 50}));
  EXPECT_EQ(plan.settings[2], (std::vector<double>{0.0075, 150}));
  EXPECT_TRUE(plan.most_accurate_last);
  const wire::SweepExpansion expansion = expand(plan);
  ASSERT_THAT(expansion.errors, ::testing::IsEmpty());
  ASSERT_EQ(expansion.jobs.size(), 3u);
  EXPECT_EQ(expansion.jobs[2].resolved.particles.count, 150);
  EXPECT_DOUBLE_EQ(expansion.jobs[2].resolved.hopper.thickness_m, 0.0075);

  const auto count = hopper::parse_tradeoff_knob("particles.count=80", error);
  ASSERT_TRUE(count.has_value()) << error;
  const hopper::TradeoffPlan both = hopper::plan_tradeoff(minimal_scene(), {*thickness, *count}, 1);
  ASSERT_EQ(both.knobs.size(), 2u);
  EXPECT_EQ(both.settings[1], (std::vector<double>{0.0025, 100}));  // the count is the user's knob
  EXPECT_THAT(plan.warnings, ::testing::IsEmpty());
  ASSERT_THAT(both.warnings, ::testing::SizeIs(1));
  EXPECT_THAT(both.warnings[0], HasSubstr("a thicker slab with the same count is a lower bed"));
}

TEST(TradeoffPlan, KnobsThatAreNotNumericalSettingsOrNotNumbersAreRefused) {
  std::string error;
  EXPECT_FALSE(hopper::parse_tradeoff_knob("particles.density_kg_m3=2500", error));
  EXPECT_THAT(error, HasSubstr("'particles.density_kg_m3' is not a numerical setting; one of"));
  EXPECT_THAT(error, HasSubstr("numerics.time_step_fraction"));
  EXPECT_FALSE(hopper::parse_tradeoff_knob("numerics.time_step_fraction=0.1,fast", error));
  EXPECT_THAT(error, HasSubstr("'fast' is not a number"));
  EXPECT_FALSE(hopper::parse_tradeoff_knob("numerics.time_step_fraction", error));
  EXPECT_THAT(error, HasSubstr("no values"));
  // A stiffness the scene's contact model does not use.
  const auto linear = hopper::parse_tradeoff_knob("material.normal_stiffness_n_m=1e4", error);
  ASSERT_TRUE(linear.has_value());
  const hopper::TradeoffPlan plan = hopper::plan_tradeoff(minimal_scene(), {*linear}, 1);
  ASSERT_EQ(plan.errors.size(), 1u);
  EXPECT_THAT(plan.errors[0], HasSubstr("hertz_mindlin takes material.youngs_modulus_pa"));
}

// The report's figure: one labelled point per setting at (wall time, deviation in %) with its
// interval, the Pareto front through its settings in order of cost, and the tolerance band.
TEST(TradeoffFigure, ShowsEverySettingTheParetoFrontAndTheTolerance) {
  using Setting = analysis::TradeoffSetting;
  const Setting fine{{"numerics.time_step_fraction", 0.1}},
      base{{"numerics.time_step_fraction", 0.2}}, coarse{{"numerics.time_step_fraction", 0.4}};
  std::vector<analysis::TradeoffRun> runs;
  for (double noise : {-0.001, 0.0, 0.001}) {
    runs.push_back({base, 0.100 + noise, 20, 1e6});
    runs.push_back({coarse, 0.097 + noise, 10, 2e6});
    runs.push_back({fine, 0.100 + noise, 40, 5e5});
  }
  const analysis::TradeoffReport report = analysis::report_tradeoff(runs);
  ASSERT_EQ(report.error, "");
  ASSERT_EQ(report.reference, 2u);  // the costliest
  const hopper::plot::Figure figure = hopper::tradeoff_figure(report, "study");
  ASSERT_EQ(figure.series.size(), 3u);
  const hopper::plot::Series& settings = figure.series[0];
  EXPECT_THAT(settings.x, ElementsAre(20, 10, 40));
  ASSERT_EQ(settings.y.size(), 3u);
  EXPECT_NEAR(settings.y[0], 0, 1e-9);
  EXPECT_NEAR(settings.y[1], -3, 1e-9);  // 0.097 against 0.100
  EXPECT_NEAR(settings.y[2], 0, 1e-9);
  EXPECT_THAT(settings.point_labels, ElementsAre("0: time_step_fraction=0.2",
                                                 "1: time_step_fraction=0.4", "2: reference"));
  ASSERT_EQ(settings.y_error.size(), 3u);
  EXPECT_NEAR(settings.y_error[0], 100 * *report.settings[0].deviation_ci95_half_width, 1e-9);
  // Cheapest first: the 10 s setting (-3%), then the 20 s one (0%); the 40 s reference is no
  // closer than the 20 s one, so it is not on the front.
  ASSERT_FALSE(report.settings[2].pareto);
  EXPECT_THAT(figure.series[1].x, ElementsAre(10, 20));
  ASSERT_EQ(figure.series[1].y.size(), 2u);
  EXPECT_NEAR(figure.series[1].y[0], -3, 1e-9);
  const hopper::plot::Series& band = figure.series[2];
  ASSERT_EQ(band.y.size(), 5u);
  EXPECT_DOUBLE_EQ(band.y[0], 2);
  EXPECT_TRUE(std::isnan(band.y[2]));
  EXPECT_DOUBLE_EQ(band.y[4], -2);
  EXPECT_EQ(band.x.front(), 10);
  EXPECT_EQ(band.x[1], 40);
  EXPECT_THAT(band.label, HasSubstr("2%"));
}

// Steady windows are the reference's runs read otherwise: every point stands at the reference's
// cost, labelled by the window it changes, and the tolerance band still has a width to show.
TEST(TradeoffFigure, AStudyOfOneCostStillShowsItsToleranceBand) {
  using Setting = analysis::TradeoffSetting;
  const Setting own{{"discharge.steady_window_end", 0.8}},
      shorter{{"discharge.steady_window_end", 0.6}};
  std::vector<analysis::TradeoffRun> runs;
  for (std::int64_t seed = 1; seed <= 2; ++seed) {
    runs.push_back({own, 0.100 + 0.001 * seed, 20, 1e6, seed});
    runs.push_back({shorter, 0.102 + 0.001 * seed, 15, 1e6, seed});
  }
  analysis::TradeoffOptions options;
  options.reference = 0;
  const hopper::plot::Figure figure =
      hopper::tradeoff_figure(analysis::report_tradeoff(runs, options), "window");
  EXPECT_THAT(figure.series[0].x, ElementsAre(20, 20));
  EXPECT_THAT(figure.series[0].point_labels,
              ElementsAre("0: reference", "1: steady_window_end=0.6"));
  const hopper::plot::Series& band = figure.series[2];
  EXPECT_LT(band.x.front(), 20);
  EXPECT_GT(band.x[1], 20);
}

}  // namespace
