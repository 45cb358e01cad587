// The plan of a speed-accuracy study (hopper tradeoff): one knob at a time around the scene's
// values, the most accurate setting last, every setting for seeds 1..N as a list sweep that the
// server's expansion accepts.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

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
}

TEST(TradeoffPlan, TheSweepIsAListOfEverySettingForEverySeedThatTheServerAccepts) {
  const dem::Scene base = minimal_scene();
  hopper::v1::Scene wire_base;
  ASSERT_TRUE(wire::scene_from_keys(hopper_test::minimal_scene_keys(), wire_base).empty());
  std::string error;
  const auto knob = hopper::parse_tradeoff_knob("particles.count=50,100", error);
  ASSERT_TRUE(knob.has_value()) << error;
  const hopper::TradeoffPlan plan = hopper::plan_tradeoff(base, {*knob}, 2);
  ASSERT_EQ(plan.settings.size(), 2u);  // the scene's own 100 is also the most accurate
  const hopper::v1::SweepSpec spec = hopper::tradeoff_sweep(plan, wire_base, "study");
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

}  // namespace
