// Validation of scenes (dem::parse_scene through the YAML reader of the client): defaults, key
// checks, number parsing, per-key ranges and the cross-field rules (docs/physics.md, Contact and
// Hopper).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "dem/scene.hpp"
#include "minimal_scene.hpp"
#include "scene_file.hpp"

namespace {

using ::testing::AllOf;
using ::testing::Contains;
using ::testing::DoubleEq;
using ::testing::DoubleNear;
using ::testing::ElementsAre;
using ::testing::Field;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;
using ::testing::SizeIs;
using ::testing::UnorderedElementsAre;

// Dotted key -> scalar text, the same shape as dem::RawScene.
using Keys = std::map<std::string, std::string>;

constexpr double kD = 0.002;  // particle diameter of the test scenes, m

Keys minimal_hertz() {
  return hopper_test::minimal_scene_keys();
}

Keys minimal_linear() {
  Keys keys = minimal_hertz();
  keys.erase("material.youngs_modulus_pa");
  keys["material.contact_model"] = "linear_spring_dashpot";
  keys["material.normal_stiffness_n_m"] = "1e4";
  return keys;
}

Keys with(Keys keys, const std::vector<std::pair<std::string, std::string>>& changes) {
  for (const auto& [key, value] : changes) keys[key] = value;
  return keys;
}

Keys without(Keys keys, const std::vector<std::string>& removed) {
  for (const auto& key : removed) keys.erase(key);
  return keys;
}

std::vector<std::string> split(const std::string& key) {
  std::vector<std::string> parts;
  std::string::size_type start = 0;
  for (auto dot = key.find('.'); dot != std::string::npos; dot = key.find('.', start)) {
    parts.push_back(key.substr(start, dot - start));
    start = dot + 1;
  }
  parts.push_back(key.substr(start));
  return parts;
}

// Writes the keys as nested block mappings, the way scene files are written.
std::string to_yaml(const Keys& keys) {
  std::string out;
  std::vector<std::string> open;  // path of the mapping the previous key was written in
  for (const auto& [key, value] : keys) {
    const std::vector<std::string> parts = split(key);
    std::size_t common = 0;
    while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common]) {
      ++common;
    }
    open.resize(common);
    for (std::size_t i = common; i + 1 < parts.size(); ++i) {
      out += std::string(2 * i, ' ') + parts[i] + ":\n";
      open.push_back(parts[i]);
    }
    out += std::string(2 * (parts.size() - 1), ' ') + parts.back() + ": " + value + "\n";
  }
  return out;
}

hopper::SceneFileResult read(const Keys& keys) {
  return hopper::read_scene_text(to_yaml(keys), "test.yaml");
}

// The "file:line: key: message" errors of a scene; a scene is returned exactly when there are none.
std::vector<std::string> errors_of(const Keys& keys) {
  hopper::SceneFileResult result = read(keys);
  EXPECT_EQ(result.scene.has_value(), result.errors.empty()) << to_yaml(keys);
  return result.errors;
}

// The scene of keys that must be valid.
std::optional<dem::Scene> scene_of(const Keys& keys) {
  hopper::SceneFileResult result = read(keys);
  EXPECT_THAT(result.errors, IsEmpty()) << to_yaml(keys);
  return result.scene;
}

// Numbers as the messages write them.
// Derived quantities in messages carry four significant digits.
std::string number(double value) {
  std::ostringstream out;
  out.precision(4);
  out << value;
  return out.str();
}

// ---------------------------------------------------------------------------------------------
// Defaults

TEST(SceneDefaults, MinimalHertzSceneParsesWithDefaults) {
  const std::optional<dem::Scene> parsed = scene_of(minimal_hertz());
  ASSERT_TRUE(parsed.has_value());
  const dem::Scene& s = *parsed;
  // The given keys.
  EXPECT_EQ(s.particles.count, 100);
  EXPECT_DOUBLE_EQ(s.particles.diameter_m, kD);
  EXPECT_DOUBLE_EQ(s.particles.density_kg_m3, 2500);
  EXPECT_DOUBLE_EQ(s.material.youngs_modulus_pa, 5e7);
  EXPECT_DOUBLE_EQ(s.hopper.bin_width_m, 0.04);
  EXPECT_DOUBLE_EQ(s.hopper.bin_height_m, 0.08);
  EXPECT_DOUBLE_EQ(s.hopper.outlet_width_m, 0.01);
  EXPECT_DOUBLE_EQ(s.hopper.half_angle_deg, 60);
  EXPECT_DOUBLE_EQ(s.hopper.thickness_m, 0.005);
  // Defaults.
  EXPECT_EQ(s.name, "");
  EXPECT_EQ(s.seed, 1);
  EXPECT_DOUBLE_EQ(s.gravity_m_s2, 9.81);
  EXPECT_DOUBLE_EQ(s.particles.diameter_spread, 0);
  EXPECT_EQ(s.material.contact_model, dem::ContactModel::hertz_mindlin);
  EXPECT_DOUBLE_EQ(s.material.poisson_ratio, 0.3);
  EXPECT_DOUBLE_EQ(s.material.particle_particle.restitution, 0.94);
  EXPECT_DOUBLE_EQ(s.material.particle_wall.restitution, 0.9);
  EXPECT_DOUBLE_EQ(s.material.particle_particle.friction, 0.2);
  EXPECT_DOUBLE_EQ(s.material.particle_wall.friction, 0.2);
  EXPECT_DOUBLE_EQ(s.material.particle_particle.rolling_friction, 0);
  EXPECT_DOUBLE_EQ(s.material.particle_wall.rolling_friction, 0);
  EXPECT_EQ(s.hopper.thickness_boundary, dem::ThicknessBoundary::periodic);
  EXPECT_DOUBLE_EQ(s.fill.settle_kinetic_energy_ratio, 1e-4);
  EXPECT_DOUBLE_EQ(s.fill.max_settle_time_s, 2);
  EXPECT_DOUBLE_EQ(s.discharge.end_mass_fraction, 1);
  EXPECT_DOUBLE_EQ(s.discharge.max_time_s, 30);
  EXPECT_DOUBLE_EQ(s.discharge.jam_time_s, 1);
  EXPECT_DOUBLE_EQ(s.discharge.steady_window_start, 0.2);
  EXPECT_DOUBLE_EQ(s.discharge.steady_window_end, 0.8);
  EXPECT_EQ(s.numerics.health_check_interval_steps, 200);
  EXPECT_DOUBLE_EQ(s.numerics.max_overlap_fraction, 0.05);
  EXPECT_DOUBLE_EQ(s.output.sample_interval_s, 0.01);
  EXPECT_DOUBLE_EQ(s.output.vtk_interval_s, 0);
  // Derived defaults.
  EXPECT_DOUBLE_EQ(s.numerics.time_step_fraction, 0.2);
  EXPECT_DOUBLE_EQ(s.numerics.neighbor_skin_m, 0.2 * kD);
  EXPECT_DOUBLE_EQ(s.discharge.removal_depth_m, 2 * kD);
}

TEST(SceneDefaults, DerivedDefaultsFollowTheDiameter) {
  const std::optional<dem::Scene> parsed =
      scene_of(with(minimal_hertz(), {
                                         {"particles.diameter_m", "0.001"},
                                     }));
  ASSERT_TRUE(parsed.has_value());
  EXPECT_DOUBLE_EQ(parsed->numerics.neighbor_skin_m, 0.2 * 0.001);
  EXPECT_DOUBLE_EQ(parsed->discharge.removal_depth_m, 2 * 0.001);
}

TEST(SceneDefaults, LinearSceneDefaultsToSmallerTimeStepFraction) {
  const std::optional<dem::Scene> parsed = scene_of(minimal_linear());
  ASSERT_TRUE(parsed.has_value());
  EXPECT_EQ(parsed->material.contact_model, dem::ContactModel::linear_spring_dashpot);
  EXPECT_DOUBLE_EQ(parsed->material.normal_stiffness_n_m, 1e4);
  EXPECT_DOUBLE_EQ(parsed->numerics.time_step_fraction, 0.05);
}

// Each preset sets the time-step fraction of its contact model; balanced is the default.
TEST(SceneFidelity, PresetSetsTheTimeStepFractionOfEachModel) {
  const std::vector<std::tuple<std::string, double, double>> presets = {
      {"fast", 0.4, 0.1}, {"balanced", 0.2, 0.05}, {"accurate", 0.1, 0.025}};
  for (const auto& [name, hertz, linear] : presets) {
    const std::optional<dem::Scene> h = scene_of(with(minimal_hertz(), {{"fidelity", name}}));
    const std::optional<dem::Scene> l = scene_of(with(minimal_linear(), {{"fidelity", name}}));
    ASSERT_TRUE(h && l) << name;
    EXPECT_DOUBLE_EQ(h->numerics.time_step_fraction, hertz) << name;
    EXPECT_DOUBLE_EQ(l->numerics.time_step_fraction, linear) << name;
  }
  EXPECT_EQ(scene_of(minimal_hertz())->fidelity, dem::Fidelity::balanced);
}

// An explicit knob overrides the preset, which still fills in what the scene leaves out.
TEST(SceneFidelity, ExplicitTimeStepFractionOverridesThePreset) {
  const std::optional<dem::Scene> parsed = scene_of(
      with(minimal_hertz(), {{"fidelity", "fast"}, {"numerics.time_step_fraction", "0.15"}}));
  ASSERT_TRUE(parsed.has_value());
  EXPECT_EQ(parsed->fidelity, dem::Fidelity::fast);
  EXPECT_DOUBLE_EQ(parsed->numerics.time_step_fraction, 0.15);
}

TEST(SceneFidelity, UnknownPresetRefusedWithTheChoices) {
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"fidelity", "quick"}})),
              ElementsAre(AllOf(HasSubstr("fidelity"), HasSubstr("quick"),
                                HasSubstr("fast, balanced, accurate"))));
}

TEST(SceneDefaults, GivenValuesReplaceDerivedDefaults) {
  const std::optional<dem::Scene> parsed =
      scene_of(with(minimal_hertz(), {
                                         {"numerics.time_step_fraction", "0.1"},
                                         {"numerics.neighbor_skin_m", "0.0001"},
                                         {"discharge.removal_depth_m", "0.01"},
                                         {"material.particle_wall.restitution", "0.5"},
                                         {"gravity_m_s2", "1.62"},
                                         {"name", "moon"},
                                         {"seed", "42"},
                                     }));
  ASSERT_TRUE(parsed.has_value());
  EXPECT_DOUBLE_EQ(parsed->numerics.time_step_fraction, 0.1);
  EXPECT_DOUBLE_EQ(parsed->numerics.neighbor_skin_m, 0.0001);
  EXPECT_DOUBLE_EQ(parsed->discharge.removal_depth_m, 0.01);
  EXPECT_DOUBLE_EQ(parsed->material.particle_wall.restitution, 0.5);
  EXPECT_DOUBLE_EQ(parsed->material.particle_particle.restitution, 0.94);
  EXPECT_DOUBLE_EQ(parsed->gravity_m_s2, 1.62);
  EXPECT_EQ(parsed->name, "moon");
  EXPECT_EQ(parsed->seed, 42);
}

TEST(SceneDefaults, ParseSceneAcceptsRawSceneDirectly) {
  const dem::SceneParseResult result = dem::parse_scene(minimal_hertz());
  EXPECT_THAT(result.errors, IsEmpty());
  ASSERT_TRUE(result.scene.has_value());
  EXPECT_DOUBLE_EQ(result.scene->material.particle_particle.restitution, 0.94);
}

// ---------------------------------------------------------------------------------------------
// Unknown and missing keys

TEST(SceneKeys, UnknownTopLevelKeyRefused) {
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"gravity", "9.81"}})),
              ElementsAre(HasSubstr("gravity: unknown key")));
}

TEST(SceneKeys, UnknownNestedKeyRefused) {
  Keys keys = without(minimal_hertz(), {"hopper.outlet_width_m"});
  keys["hopper.outlet_widht_m"] = "0.01";
  EXPECT_THAT(errors_of(keys),
              UnorderedElementsAre(HasSubstr("hopper.outlet_widht_m: unknown key; did you mean "
                                             "'hopper.outlet_width_m'?"),
                                   HasSubstr("hopper.outlet_width_m: missing: required")));
}

TEST(SceneKeys, UnknownSectionRefused) {
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"hoper.bin_width_m", "0.04"}})),
              ElementsAre(HasSubstr("hoper.bin_width_m: unknown key; did you mean "
                                    "'hopper.bin_width_m'?")));
}

TEST(SceneKeys, UnknownKeyAtParseSceneLevelNamesTheKey) {
  const dem::SceneParseResult result =
      dem::parse_scene(with(minimal_hertz(), {{"particles.colour", "red"}}));
  EXPECT_FALSE(result.scene.has_value());
  EXPECT_THAT(result.errors,
              ElementsAre(AllOf(Field(&dem::FieldError::key, "particles.colour"),
                                Field(&dem::FieldError::message, HasSubstr("unknown")))));
}

TEST(SceneKeys, ThreeMissingRequiredKeysAllReported) {
  const std::vector<std::string> errors = errors_of(without(
      minimal_hertz(), {"particles.count", "hopper.bin_width_m", "particles.density_kg_m3"}));
  EXPECT_THAT(errors, SizeIs(3));
  EXPECT_THAT(errors, UnorderedElementsAre(
                          HasSubstr("particles.count: missing: required ([1, 2000000])"),
                          HasSubstr("hopper.bin_width_m: missing: required ((0, 10] m)"),
                          HasSubstr("particles.density_kg_m3: missing: required ((0, 100000] "
                                    "kg/m^3)")));
}

TEST(SceneKeys, EmptyMappingReportsEveryRequiredKey) {
  const hopper::SceneFileResult result = hopper::read_scene_text("{}\n", "test.yaml");
  EXPECT_FALSE(result.scene.has_value());
  EXPECT_THAT(
      result.errors,
      UnorderedElementsAre(
          HasSubstr("particles.count: missing"), HasSubstr("particles.diameter_m: missing"),
          HasSubstr("particles.density_kg_m3: missing"), HasSubstr("hopper.bin_width_m: missing"),
          HasSubstr("hopper.bin_height_m: missing"), HasSubstr("hopper.outlet_width_m: missing"),
          HasSubstr("hopper.half_angle_deg: missing"), HasSubstr("hopper.thickness_m: missing"),
          // The default contact model needs a Young's modulus too.
          HasSubstr("material.youngs_modulus_pa: missing")));
}

// ---------------------------------------------------------------------------------------------
// Numbers

TEST(SceneNumbers, NonNumericTextRefused) {
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"particles.diameter_m", "2 mm"}})),
              ElementsAre(HasSubstr("particles.diameter_m: '2 mm' is not a finite number")));
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"particles.diameter_m", "0.002m"}})),
              ElementsAre(HasSubstr("particles.diameter_m: '0.002m' is not a finite number")));
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"particles.count", "many"}})),
              ElementsAre(HasSubstr("particles.count: 'many' is not a finite number")));
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"gravity_m_s2", "true"}})),
              ElementsAre(HasSubstr("gravity_m_s2: 'true' is not a finite number")));
}

// The header promises that every message names the allowed range (FieldError::message).
TEST(SceneNumbers, NonNumericTextMessageNamesTheRange) {
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"particles.diameter_m", "2 mm"}})),
              ElementsAre(AllOf(HasSubstr("particles.diameter_m: '2 mm'"), HasSubstr("(0, 1] m"))));
}

TEST(SceneNumbers, NanAndInfinityRefused) {
  for (const std::string text :
       {"nan", "NaN", ".nan", "inf", "-inf", ".inf", "infinity", "1e999"}) {
    SCOPED_TRACE(text);
    EXPECT_THAT(
        errors_of(with(minimal_hertz(), {{"particles.density_kg_m3", text}})),
        ElementsAre(HasSubstr("particles.density_kg_m3: '" + text + "' is not a finite number")));
  }
}

TEST(SceneNumbers, NanRefusedForUnboundedAboveKey) {
  // time_step_fraction has no upper bound in the schema, only the cross-field stability limit.
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"numerics.time_step_fraction", "nan"}})),
              ElementsAre(HasSubstr("numerics.time_step_fraction: 'nan' is not a finite number")));
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"numerics.time_step_fraction", "inf"}})),
              ElementsAre(HasSubstr("numerics.time_step_fraction: 'inf' is not a finite number")));
}

TEST(SceneNumbers, NonIntegerParticleCountRefused) {
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"particles.count", "10.5"}})),
              ElementsAre(HasSubstr("particles.count: 10.5 is not a whole number")));
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"numerics.health_check_interval_steps", "2.5"}})),
              ElementsAre(HasSubstr("numerics.health_check_interval_steps: 2.5 is not a whole "
                                    "number")));
}

TEST(SceneNumbers, NonIntegerParticleCountMessageNamesTheRange) {
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"particles.count", "10.5"}})),
              ElementsAre(AllOf(HasSubstr("particles.count: 10.5"), HasSubstr("[1, 2000000]"))));
}

TEST(SceneNumbers, IntegerWrittenWithExponentAccepted) {
  const std::optional<dem::Scene> parsed =
      scene_of(with(minimal_hertz(), {{"particles.count", "1e2"}, {"seed", "7.0"}}));
  ASSERT_TRUE(parsed.has_value());
  EXPECT_EQ(parsed->particles.count, 100);
  EXPECT_EQ(parsed->seed, 7);
}

// ---------------------------------------------------------------------------------------------
// Ranges of single keys

struct OutOfRange {
  std::string key;
  std::string text;      // the value written in the file
  std::string expected;  // "<value> is outside the allowed range <range>"
};

class SceneRange : public ::testing::TestWithParam<OutOfRange> {};

TEST_P(SceneRange, RefusedWithKeyValueAndRange) {
  const OutOfRange& c = GetParam();
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{c.key, c.text}})),
              ElementsAre(HasSubstr(c.key + ": " + c.expected)));
}

INSTANTIATE_TEST_SUITE_P(
    SceneBounds, SceneRange,
    ::testing::Values(
        // Below the lower bound.
        OutOfRange{"particles.diameter_m", "-0.002",
                   "-0.002 is outside the allowed range (0, 1] m"},
        OutOfRange{"particles.density_kg_m3", "-2500",
                   "-2500 is outside the allowed range (0, 100000] kg/m^3"},
        OutOfRange{"particles.count", "0", "0 is outside the allowed range [1, 2000000]"},
        OutOfRange{"material.youngs_modulus_pa", "1000",
                   "1000 is outside the allowed range [10000, 1e+12] Pa"},
        OutOfRange{"material.poisson_ratio", "-0.1", "-0.1 is outside the allowed range [0, 0.5)"},
        OutOfRange{"material.particle_particle.friction", "-0.1",
                   "-0.1 is outside the allowed range [0, 10]"},
        OutOfRange{"hopper.half_angle_deg", "-10", "-10 is outside the allowed range (0, 90] deg"},
        OutOfRange{"output.vtk_interval_s", "-1", "-1 is outside the allowed range [0, 100] s"},
        OutOfRange{"numerics.health_check_interval_steps", "0",
                   "0 is outside the allowed range [1, 1e+09]"},
        // Exclusive lower bound hit exactly.
        OutOfRange{"particles.diameter_m", "0", "0 is outside the allowed range (0, 1] m"},
        OutOfRange{"hopper.half_angle_deg", "0", "0 is outside the allowed range (0, 90] deg"},
        OutOfRange{"gravity_m_s2", "0", "0 is outside the allowed range (0, 1000] m/s^2"},
        OutOfRange{"material.particle_particle.restitution", "0",
                   "0 is outside the allowed range (0, 1]"},
        OutOfRange{"numerics.time_step_fraction", "0", "0 is outside the allowed range (0, inf)"},
        OutOfRange{"discharge.end_mass_fraction", "0", "0 is outside the allowed range (0, 1]"},
        // Above the upper bound.
        OutOfRange{"particles.diameter_m", "1.5", "1.5 is outside the allowed range (0, 1] m"},
        OutOfRange{"particles.count", "2000001",
                   "2000001 is outside the allowed range [1, 2000000]"},
        OutOfRange{"particles.diameter_spread", "0.6", "0.6 is outside the allowed range [0, 0.5]"},
        OutOfRange{"hopper.half_angle_deg", "90.5",
                   "90.5 is outside the allowed range (0, 90] deg"},
        OutOfRange{"material.particle_wall.restitution", "1.1",
                   "1.1 is outside the allowed range (0, 1]"},
        OutOfRange{"material.particle_wall.rolling_friction", "2",
                   "2 is outside the allowed range [0, 1]"},
        OutOfRange{"gravity_m_s2", "1001", "1001 is outside the allowed range (0, 1000] m/s^2"},
        OutOfRange{"hopper.bin_height_m", "101", "101 is outside the allowed range (0, 100] m"},
        // Exclusive upper bound hit exactly.
        OutOfRange{"material.poisson_ratio", "0.5", "0.5 is outside the allowed range [0, 0.5)"},
        OutOfRange{"discharge.steady_window_start", "1", "1 is outside the allowed range [0, 1)"}),
    [](const ::testing::TestParamInfo<OutOfRange>& info) {
      std::string name = std::to_string(info.index) + "_" + info.param.key;
      for (char& c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      }
      return name;
    });

TEST(SceneBounds, InclusiveBoundsAccepted) {
  const std::vector<std::pair<std::string, std::string>> accepted = {
      {"hopper.half_angle_deg", "90"},
      {"material.poisson_ratio", "0"},
      {"material.poisson_ratio", "0.49"},
      {"material.particle_particle.restitution", "1"},
      {"material.particle_wall.friction", "0"},
      {"material.particle_wall.friction", "10"},
      {"material.particle_particle.rolling_friction", "1"},
      {"particles.count", "1"},
      {"discharge.steady_window_start", "0"},
      {"discharge.end_mass_fraction", "1"},
      {"output.vtk_interval_s", "0"},
      {"material.youngs_modulus_pa", "10000"},
      {"seed", "0"},
  };
  for (const auto& [key, text] : accepted) {
    SCOPED_TRACE(key + ": " + text);
    EXPECT_THAT(errors_of(with(minimal_hertz(), {{key, text}})), IsEmpty());
  }
}

TEST(SceneBounds, HalfAngleNinetyIsAFlatBottom) {
  const std::optional<dem::Scene> parsed =
      scene_of(with(minimal_hertz(), {{"hopper.half_angle_deg", "90"}}));
  ASSERT_TRUE(parsed.has_value());
  EXPECT_DOUBLE_EQ(parsed->hopper.half_angle_deg, 90);
}

// A value just outside a bound must not be reported as the bound itself: the message rounds the
// value to 10 significant digits and then claims that 90 is outside (0, 90].
TEST(SceneBounds, MessageQuotesTheRefusedValueFaithfully) {
  const std::vector<std::string> errors =
      errors_of(with(minimal_hertz(), {{"hopper.half_angle_deg", "90.0000000001"}}));
  ASSERT_THAT(errors, SizeIs(1));
  EXPECT_THAT(errors[0], Not(HasSubstr("hopper.half_angle_deg: 90 is outside")));
  EXPECT_THAT(errors[0], HasSubstr("90.0000000001"));
}

// The seed's upper bound is 2^53 = 9007199254740992; the range is printed rounded up to
// 9.007199255e+15, so a seed within the printed range is refused with a self-contradictory
// message.
TEST(SceneBounds, SeedRangeIsPrintedExactly) {
  const std::vector<std::string> errors =
      errors_of(with(minimal_hertz(), {{"seed", "9007199254800000"}}));
  ASSERT_THAT(errors, SizeIs(1));
  EXPECT_THAT(errors[0], HasSubstr("seed: "));
  EXPECT_THAT(errors[0], Not(HasSubstr("9.007199255e+15 is outside the allowed range [0, "
                                       "9.007199255e+15]")));
}

// Integers are read through a double, so 2^53 + 1 rounds to 2^53 and is accepted (as a different
// seed) although it is above the upper bound.
TEST(SceneBounds, SeedAboveTwoToTheFiftyThreeRefused) {
  const hopper::SceneFileResult result =
      read(with(minimal_hertz(), {{"seed", "9007199254740993"}}));
  EXPECT_THAT(result.errors, Contains(HasSubstr("seed: ")));
  if (result.scene) {
    EXPECT_EQ(result.scene->seed, 9007199254740993) << "the seed read is not the seed written";
  }
}

TEST(SceneBounds, EnumMisspellingListsTheChoices) {
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"material.contact_model", "hertz"}})),
              ElementsAre(HasSubstr("material.contact_model: 'hertz' is not one of hertz_mindlin, "
                                    "linear_spring_dashpot")));
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"hopper.thickness_boundary", "period"}})),
              ElementsAre(HasSubstr("hopper.thickness_boundary: 'period' is not one of periodic, "
                                    "walls")));
  // Spellings are exact, case included.
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"material.contact_model", "Hertz_Mindlin"}})),
              ElementsAre(HasSubstr("'Hertz_Mindlin' is not one of hertz_mindlin")));
}

// Free text is bounded, and a refused value is quoted in part: a request cannot make the server
// store or echo megabytes.
TEST(SceneBounds, ANameLongerThan200BytesIsRefused) {
  EXPECT_TRUE(dem::parse_scene(with(minimal_hertz(), {{"name", std::string(200, 'n')}})).scene);
  const dem::SceneParseResult result =
      dem::parse_scene(with(minimal_hertz(), {{"name", std::string(1 << 20, 'n')}}));
  EXPECT_FALSE(result.scene.has_value());
  EXPECT_THAT(result.errors, ElementsAre(AllOf(Field(&dem::FieldError::key, "name"),
                                               Field(&dem::FieldError::message,
                                                     HasSubstr("1048576 bytes; allowed text of at "
                                                               "most 200 bytes")))));
}

TEST(SceneBounds, AHugeRefusedValueOrKeyIsQuotedInPart) {
  const std::string huge(1 << 20, 'x');
  for (const char* key : {"material.contact_model", "particles.count", "gravity_m_s2"}) {
    const dem::SceneParseResult result = dem::parse_scene(with(minimal_hertz(), {{key, huge}}));
    ASSERT_EQ(result.errors.size(), 1u) << key;
    EXPECT_LT(result.errors[0].message.size(), 400u) << key;
    EXPECT_THAT(result.errors[0].message, HasSubstr("(1048576 bytes)")) << key;
  }
  const dem::SceneParseResult unknown = dem::parse_scene(with(minimal_hertz(), {{huge, "1"}}));
  ASSERT_EQ(unknown.errors.size(), 1u);
  EXPECT_LT(unknown.errors[0].key.size(), 200u);
  EXPECT_THAT(unknown.errors[0].message, HasSubstr("unknown key"));
}

// ---------------------------------------------------------------------------------------------
// Cross-field rules

TEST(SceneCrossField, OutletEqualToDiameterRefused) {
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"hopper.outlet_width_m", "0.002"}})),
              ElementsAre(HasSubstr("hopper.outlet_width_m: 0.002 m is not wider than the largest "
                                    "particle diameter 0.002 m")));
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"hopper.outlet_width_m", "0.001"}})),
              ElementsAre(HasSubstr("hopper.outlet_width_m: 0.001 m is not wider than")));
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"hopper.outlet_width_m", "0.0021"}})), IsEmpty());
}

TEST(SceneCrossField, OutletComparedWithTheLargestDiameterOfASpread) {
  // d_max = 0.002 * 1.2 = 0.0024 m; the thickness is raised to keep the periodic rule quiet.
  const Keys spread = with(minimal_hertz(),
                           {{"particles.diameter_spread", "0.2"}, {"hopper.thickness_m", "0.006"}});
  EXPECT_THAT(errors_of(with(spread, {{"hopper.outlet_width_m", "0.0022"}})),
              ElementsAre(HasSubstr("hopper.outlet_width_m: 0.0022 m is not wider than the largest "
                                    "particle diameter 0.0024 m")));
  EXPECT_THAT(errors_of(with(spread, {{"hopper.outlet_width_m", "0.0025"}})), IsEmpty());
}

TEST(SceneCrossField, OutletNotNarrowerThanBinRefused) {
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"hopper.outlet_width_m", "0.04"}})),
              ElementsAre(HasSubstr("hopper.outlet_width_m: 0.04 m must be narrower than "
                                    "hopper.bin_width_m = 0.04 m")));
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"hopper.outlet_width_m", "0.05"}})),
              ElementsAre(HasSubstr("hopper.outlet_width_m: 0.05 m must be narrower than "
                                    "hopper.bin_width_m = 0.04 m")));
}

TEST(SceneCrossField, BinNarrowerThanThreeDiametersRefused) {
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"hopper.bin_width_m", "0.005"},
                                               {"hopper.outlet_width_m", "0.003"}})),
              ElementsAre(HasSubstr("hopper.bin_width_m: 0.005 m is narrower than three particle "
                                    "diameters (0.006 m)")));
}

TEST(SceneCrossField, HertzWithoutYoungsModulusRefused) {
  EXPECT_THAT(errors_of(without(minimal_hertz(), {"material.youngs_modulus_pa"})),
              ElementsAre(AllOf(HasSubstr("material.youngs_modulus_pa: missing: required when "
                                          "material.contact_model is hertz_mindlin"),
                                HasSubstr("[10000, 1e+12] Pa"))));
}

TEST(SceneCrossField, LinearWithoutNormalStiffnessRefused) {
  EXPECT_THAT(errors_of(without(minimal_linear(), {"material.normal_stiffness_n_m"})),
              ElementsAre(AllOf(HasSubstr("material.normal_stiffness_n_m: missing: required when "
                                          "material.contact_model is linear_spring_dashpot"),
                                HasSubstr("(0, 1e+12] N/m"))));
}

TEST(SceneCrossField, WaltonBraunWithoutItsLoadingStiffnessRefused) {
  const Keys walton_braun = with(minimal_linear(), {{"material.contact_model", "walton_braun"}});
  EXPECT_THAT(errors_of(walton_braun), IsEmpty());
  EXPECT_THAT(errors_of(without(walton_braun, {"material.normal_stiffness_n_m"})),
              ElementsAre(HasSubstr("material.normal_stiffness_n_m: missing: required when "
                                    "material.contact_model is walton_braun")));
}

TEST(SceneCrossField, EachModelNeedsOnlyItsOwnStiffness) {
  EXPECT_THAT(errors_of(minimal_linear()), IsEmpty());  // no Young's modulus
  EXPECT_THAT(errors_of(minimal_hertz()), IsEmpty());   // no normal stiffness
}

// Every image of a neighbour is seen, so a periodic thickness need only keep a particle out of
// reach of its own image: above d when dry, above d + h_rupture when wet.
TEST(SceneCrossField, PeriodicThicknessWithinTheInteractionRangeRefused) {
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"hopper.thickness_m", "0.002"}})),
              ElementsAre(HasSubstr("hopper.thickness_m: 0.002 m is not above the interaction "
                                    "range d_max + bridge rupture distance = 0.002 m")));
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"hopper.thickness_m", "0.0021"}})), IsEmpty());
  // Wet with V/R^3 = 0.1: h_rupture = 0.1^(1/3) R = 0.4642 mm, so d + h_rupture = 2.464 mm.
  const Keys wet = with(minimal_hertz(), {{"liquid.bond_number", "1"},
                                          {"liquid.volume_ratio", "0.1"},
                                          {"liquid.viscosity_pa_s", "0"}});
  EXPECT_THAT(errors_of(with(wet, {{"hopper.thickness_m", "0.0024"}})),
              ElementsAre(HasSubstr("= 0.002464 m")));
  EXPECT_THAT(errors_of(with(wet, {{"hopper.thickness_m", "0.0025"}})), IsEmpty());
}

TEST(SceneCrossField, ThinThicknessAllowedBetweenWalls) {
  const Keys walls = with(minimal_hertz(), {{"hopper.thickness_boundary", "walls"}});
  EXPECT_THAT(errors_of(with(walls, {{"hopper.thickness_m", "0.0047"}})), IsEmpty());
  EXPECT_THAT(errors_of(with(walls, {{"hopper.thickness_m", "0.002"}})),
              ElementsAre(HasSubstr("hopper.thickness_m: 0.002 m is not wider than the largest "
                                    "particle diameter 0.002 m")));
}

TEST(SceneCrossField, SteadyWindowStartNotBelowEndRefused) {
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"discharge.steady_window_start", "0.8"}})),
              ElementsAre(HasSubstr("discharge.steady_window_start: 0.8 must be below "
                                    "discharge.steady_window_end = 0.8")));
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"discharge.steady_window_start", "0.6"},
                                               {"discharge.steady_window_end", "0.5"}})),
              ElementsAre(HasSubstr("discharge.steady_window_start: 0.6 must be below "
                                    "discharge.steady_window_end = 0.5")));
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"discharge.steady_window_start", "0.79"}})),
              IsEmpty());
}

// Rayleigh time of docs/physics.md, Contact, for the mono-disperse test scenes.
double rayleigh_time_s(double d, double rho, double youngs, double nu) {
  const double shear = youngs / (2 * (1 + nu));
  return std::numbers::pi * (d / 2) * std::sqrt(rho / shear) / (0.1631 * nu + 0.8766);
}

TEST(SceneCrossField, HertzTimeStepFractionAboveLimitRefused) {
  const std::optional<dem::Scene> at_limit =
      scene_of(with(minimal_hertz(), {{"numerics.time_step_fraction", "0.4"}}));
  ASSERT_TRUE(at_limit.has_value());
  const double t_r = rayleigh_time_s(kD, 2500, 5e7, 0.3);
  const double limit_s = dem::time_step_s(*at_limit);
  EXPECT_THAT(limit_s, DoubleNear(0.4 * t_r, 1e-9 * t_r));
  EXPECT_DOUBLE_EQ(dem::max_time_step_fraction(dem::ContactModel::hertz_mindlin), 0.4);

  dem::Scene over = *at_limit;
  over.numerics.time_step_fraction = 0.41;
  const double dt_s = dem::time_step_s(over);
  EXPECT_THAT(dt_s, DoubleNear(0.41 * t_r, 1e-9 * t_r));

  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"numerics.time_step_fraction", "0.41"}})),
              ElementsAre(AllOf(
                  HasSubstr("numerics.time_step_fraction: 0.41 gives dt = " + number(dt_s) + " s"),
                  HasSubstr("above the stability limit " + number(limit_s) + " s"),
                  HasSubstr("Rayleigh"))));
}

TEST(SceneCrossField, LinearTimeStepFractionAboveLimitRefused) {
  const std::optional<dem::Scene> at_limit =
      scene_of(with(minimal_linear(), {{"numerics.time_step_fraction", "0.2"}}));
  ASSERT_TRUE(at_limit.has_value());
  EXPECT_DOUBLE_EQ(dem::max_time_step_fraction(dem::ContactModel::linear_spring_dashpot), 0.2);
  // Contact time pi sqrt(m*/k_n) with m* = m/2 for two equal particles.
  const double mass = 2500 * std::numbers::pi * kD * kD * kD / 6;
  const double t_c = std::numbers::pi * std::sqrt(0.5 * mass / 1e4);
  const double limit_s = dem::time_step_s(*at_limit);
  EXPECT_THAT(limit_s, DoubleNear(0.2 * t_c, 1e-9 * t_c));

  dem::Scene over = *at_limit;
  over.numerics.time_step_fraction = 0.21;
  const double dt_s = dem::time_step_s(over);
  EXPECT_THAT(dt_s, DoubleNear(0.21 * t_c, 1e-9 * t_c));

  EXPECT_THAT(errors_of(with(minimal_linear(), {{"numerics.time_step_fraction", "0.21"}})),
              ElementsAre(AllOf(
                  HasSubstr("numerics.time_step_fraction: 0.21 gives dt = " + number(dt_s) + " s"),
                  HasSubstr("above the stability limit " + number(limit_s) + " s"),
                  HasSubstr("contact time"))));
  // 0.3 is below the Hertz limit but above the linear one.
  EXPECT_THAT(errors_of(with(minimal_linear(), {{"numerics.time_step_fraction", "0.3"}})),
              ElementsAre(HasSubstr("numerics.time_step_fraction: 0.3 gives dt")));
}

// Walton-Braun unloads on k2 = k1/e^2: its contact time, and with it the step, is that of the
// stiffer spring, for the smaller of the two restitutions.
TEST(SceneCrossField, WaltonBraunTimeStepIsAFractionOfTheUnloadingContactTime) {
  const std::optional<dem::Scene> scene =
      scene_of(with(minimal_linear(), {{"material.contact_model", "walton_braun"},
                                       {"material.particle_particle.restitution", "0.8"},
                                       {"material.particle_wall.restitution", "0.5"},
                                       {"numerics.time_step_fraction", "0.2"}}));
  ASSERT_TRUE(scene.has_value());
  const double mass = 2500 * std::numbers::pi * kD * kD * kD / 6;
  const double t_c = std::numbers::pi * std::sqrt(0.5 * mass * 0.5 * 0.5 / 1e4);
  EXPECT_THAT(dem::time_step_s(*scene), DoubleNear(0.2 * t_c, 1e-9 * t_c));
}

TEST(SceneCrossField, MoreParticlesThanTheBinHoldsRefused) {
  const std::optional<dem::Scene> small = scene_of(minimal_hertz());
  ASSERT_TRUE(small.has_value());
  const std::int64_t capacity = dem::bin_capacity(*small);
  ASSERT_GT(capacity, 100);
  ASSERT_LT(capacity, 2000000);

  const std::optional<dem::Scene> full =
      scene_of(with(minimal_hertz(), {{"particles.count", std::to_string(capacity)}}));
  ASSERT_TRUE(full.has_value());
  EXPECT_EQ(dem::bin_capacity(*full), capacity);

  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"particles.count", std::to_string(capacity + 1)}})),
              ElementsAre(HasSubstr("particles.count: " + std::to_string(capacity + 1) +
                                    " particles do not fit in the bin: the fill places at most " +
                                    std::to_string(capacity))));
}

TEST(SceneCrossField, SeveralCrossFieldErrorsReportedAtOnce) {
  const std::vector<std::string> errors =
      errors_of(with(minimal_hertz(), {{"hopper.outlet_width_m", "0.002"},
                                       {"hopper.thickness_m", "0.0019"},
                                       {"discharge.steady_window_start", "0.9"},
                                       {"numerics.time_step_fraction", "0.5"}}));
  EXPECT_THAT(errors, UnorderedElementsAre(HasSubstr("hopper.outlet_width_m: "),
                                           HasSubstr("hopper.thickness_m: "),
                                           HasSubstr("discharge.steady_window_start: "),
                                           HasSubstr("numerics.time_step_fraction: ")));
}

TEST(SceneCrossField, SeveralFieldErrorsReportedAtOnce) {
  Keys keys = with(minimal_hertz(), {{"material.particle_particle.restitution", "2"},
                                     {"particles.count", "10.5"},
                                     {"hopper.half_angle_deg", "0"},
                                     {"material.contact_model", "hertz"},
                                     {"hopper.outlet_widht_m", "0.01"}});
  keys.erase("particles.density_kg_m3");
  EXPECT_THAT(
      errors_of(keys),
      UnorderedElementsAre(HasSubstr("material.particle_particle.restitution: 2 is outside"),
                           HasSubstr("particles.count: 10.5 is not a whole number"),
                           HasSubstr("hopper.half_angle_deg: 0 is outside"),
                           HasSubstr("material.contact_model: 'hertz' is not one of"),
                           HasSubstr("hopper.outlet_widht_m: unknown key"),
                           HasSubstr("particles.density_kg_m3: missing")));
}

// "Reports all problems at once" (scene.hpp): an error in one key must not hide a cross-field
// problem between other, valid keys.
TEST(SceneCrossField, FieldErrorDoesNotHideIndependentCrossFieldError) {
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"material.particle_wall.friction", "-1"},
                                               {"discharge.steady_window_start", "0.9"}})),
              UnorderedElementsAre(HasSubstr("material.particle_wall.friction: -1 is outside"),
                                   HasSubstr("discharge.steady_window_start: 0.9 must be below")));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Canonical text: the job store's content key

std::string canonical(const Keys& keys) {
  return dem::canonical_scene_text(*scene_of(keys));
}

TEST(SceneCanonicalText, DefaultsWrittenOutEqualLeavingThemOut) {
  EXPECT_EQ(canonical(minimal_hertz()),
            canonical(with(minimal_hertz(), {{"particles.diameter_spread", "0"},
                                             {"material.particle_particle.restitution", "0.94"},
                                             {"numerics.neighbor_skin_m", "0.0004"}})));
}

TEST(SceneCanonicalText, NameIsNotPartOfTheKey) {
  EXPECT_EQ(canonical(minimal_hertz()), canonical(with(minimal_hertz(), {{"name", "label"}})));
}

// A preset is only a way of writing numerics: naming it and writing its fraction are one scene.
TEST(SceneCanonicalText, PresetIsTheSameSceneAsItsSettings) {
  EXPECT_EQ(canonical(with(minimal_hertz(), {{"fidelity", "fast"}})),
            canonical(with(minimal_hertz(), {{"numerics.time_step_fraction", "0.4"}})));
  EXPECT_EQ(canonical(minimal_hertz()),
            canonical(with(minimal_hertz(), {{"fidelity", "balanced"}})));
  EXPECT_NE(canonical(minimal_hertz()),
            canonical(with(minimal_hertz(), {{"fidelity", "accurate"}})));
}

TEST(SceneCanonicalText, AnyChangedValueChangesTheText) {
  const std::string base = canonical(minimal_hertz());
  EXPECT_NE(base, canonical(with(minimal_hertz(), {{"seed", "2"}})));
  EXPECT_NE(base, canonical(with(minimal_hertz(), {{"hopper.outlet_width_m", "0.0100000001"}})));
  EXPECT_NE(base, canonical(with(minimal_hertz(), {{"hopper.thickness_boundary", "walls"}})));
}

TEST(SceneCanonicalText, DryTextHasEveryNonLiquidKeyOnceAndWetTextEveryKeyGiven) {
  const Keys wet_keys = with(minimal_hertz(), {{"liquid.bond_number", "1"},
                                               {"liquid.volume_ratio", "0.01"},
                                               {"liquid.viscosity_pa_s", "0"}});
  const std::string dry = canonical(minimal_hertz());
  const std::string wet = canonical(wet_keys);
  for (const dem::FieldDoc& doc : dem::scene_field_docs()) {
    if (doc.key == "name" || doc.key == "fidelity") continue;
    const bool liquid = doc.key.rfind("liquid.", 0) == 0;
    EXPECT_EQ(dry.find(doc.key + "=") != std::string::npos, !liquid) << doc.key;
    // A lip not given bridges as a face, as every scene did before the key: no line, one hash.
    const bool in_wet = doc.key != "liquid.outlet_lip_radius_m";
    EXPECT_EQ(wet.find(doc.key + "=") != std::string::npos, in_wet) << doc.key;
  }
  const std::string sharp_lip = canonical(with(wet_keys, {{"liquid.outlet_lip_radius_m", "0"}}));
  EXPECT_NE(sharp_lip.find("liquid.outlet_lip_radius_m=0\n"), std::string::npos);
  // Derived values are resolved: the surface tension of Bo = 1 appears although not given.
  const dem::Scene scene = *scene_of(wet_keys);
  char gamma[32];
  const auto end = std::to_chars(gamma, gamma + sizeof gamma, scene.liquid.surface_tension_n_m).ptr;
  EXPECT_NE(wet.find("liquid.surface_tension_n_m=" + std::string(gamma, end) + "\n"),
            std::string::npos);
}

namespace {

// A wedge taller than the bin would put the side walls' foot above their top.
TEST(SceneCrossField, InclinedWallsAboveTheBinRefused) {
  // (40 - 10) / 2 mm over tan(10 deg): 85 mm of incline in an 80 mm bin.
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"hopper.half_angle_deg", "10"}})),
              ElementsAre(AllOf(
                  HasSubstr("hopper.half_angle_deg: 10 deg gives inclined walls 0.08507 m high"),
                  HasSubstr("not below hopper.bin_height_m = 0.08 m"))));
  EXPECT_THAT(errors_of(with(minimal_hertz(), {{"hopper.half_angle_deg", "11"}})), IsEmpty());
}

// The neighbour grid indexes its cells with 32-bit integers; a bin of more than 2^31 - 1 cells
// of one diameter is refused before anything is allocated, and its capacity is still computed.
TEST(SceneCrossField, BinOfMoreGridCellsThanTheIndexHoldsRefused) {
  // 10 m x 100 m x 10 m over 1 mm cells: 1e4 * 1e4 * ~1e5 cells.
  const Keys huge = with(minimal_hertz(), {{"hopper.bin_width_m", "10"},
                                           {"hopper.bin_height_m", "100"},
                                           {"hopper.thickness_m", "10"},
                                           {"hopper.outlet_width_m", "1"},
                                           {"particles.diameter_m", "0.001"}});
  EXPECT_THAT(
      errors_of(huge),
      ElementsAre(AllOf(HasSubstr("particles.diameter_m: 0.001 m is too small for this hopper"),
                        HasSubstr("neighbour grid indexes at most 2.147e+09"))));
  // 1 m x 1 m x 0.1 m over 1 mm: 1.0e8 cells, allowed.
  EXPECT_THAT(errors_of(with(huge, {{"hopper.bin_width_m", "1"},
                                    {"hopper.bin_height_m", "1"},
                                    {"hopper.thickness_m", "0.1"},
                                    {"hopper.outlet_width_m", "0.1"}})),
              IsEmpty());
}

}  // namespace
