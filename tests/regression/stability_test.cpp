// Numerical stability at the extremes (docs/physics.md, Contact and Wet cohesion, "Stability"):
// over the range of each liquid parameter and each dry knob a scene either runs stably (not
// diverged: no NaN, energy bounded by the solver's own check, every overlap below
// numerics.max_overlap_fraction) or is refused up front with a message that gives the numbers.
// Measured outcomes are in docs/stability.md; rerun with `build/release/tests/regression_tests
// --gtest_filter='WetStability*:DryStability*'`.
//
// Parameterised tests over tables of cases:
//   WetStability/Scene.*      small hopper scenes (200 particles, short discharge) read through
//                             the scene-file API, as a user's file would be;
//   DryStability/Scene.*      the same scene dry, over the stiffness, restitution, friction, time
//                             step, outlet and particle count;
//   WetStability/BoundState.* two particles, or a particle and a floor, joined by a bridge in a
//                             bare ParticleSystem: they settle into a bound state whose overlap
//                             is the Hertz overlap under the bridge force (plus the weight).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "dem/laws/liquid_bridge.hpp"
#include "dem/scene.hpp"
#include "dem/simulation.hpp"
#include "dem/system.hpp"
#include "scene_file.hpp"

namespace {

using ::testing::HasSubstr;

// The beads and liquid of scenes/small-wet.yaml: 2.24 mm glass, E = 50 MPa softened, nu = 0.3
// (default), water (gamma = 0.072 N/m, V/V_p = 0.01, eta = 1e-3 Pa s, h_min = d/100).
constexpr double kDiameter = 2.24e-3;
constexpr double kRadius = 0.5 * kDiameter;
constexpr double kDensity = 2500;
constexpr double kYoungs = 5.0e7;
constexpr double kPoisson = 0.3;
constexpr double kGravity = 9.81;
constexpr double kWater = 0.072;
constexpr double kContent = 0.01;                                     // V/V_p
constexpr double kVolumeRatio = 4 * std::numbers::pi / 3 * kContent;  // V/R^3

double particle_mass() {
  return kDensity * std::numbers::pi * kDiameter * kDiameter * kDiameter / 6;
}

// Rayleigh time of the beads (docs/physics.md, Contact), s.
double rayleigh_time() {
  const double shear = kYoungs / (2 * (1 + kPoisson));
  return std::numbers::pi * kRadius * std::sqrt(kDensity / shear) / (0.1631 * kPoisson + 0.8766);
}

// The squeeze film's limit m*/c, c = 6 pi eta R*^2 / h_min (half the explicit stability bound
// 2 m*/c: above it the film's update overshoots and results depend on dt): the particle-wall
// pair (m* = m, R* = R) is tighter than particle-particle (m* = m/2, R* = R/2) by a factor 2, s.
double squeeze_limit(double viscosity, double min_gap) {
  return particle_mass() * min_gap / (6 * std::numbers::pi * viscosity * kRadius * kRadius);
}

// The interaction range d + h_rupture, h_rupture = (1 + beta/2) V^(1/3) (eq. 5), m: a periodic
// thickness must exceed it (a particle must not reach its own image; scene_rules.cpp's rule).
double interaction_range(double volume_ratio, double contact_angle_deg) {
  const double beta = contact_angle_deg * std::numbers::pi / 180;
  return kDiameter + (1 + 0.5 * beta) * std::cbrt(volume_ratio) * kRadius;
}

// ---------------------------------------------------------------------------------------------
// Scene matrix

// Dotted scene keys -> values; a change with an empty value removes the key.
using Keys = std::map<std::string, std::string>;
using Changes = std::vector<std::pair<std::string, std::string>>;

// scenes/small-wet.yaml cut to a test size: 200 particles (about five layers) in the same bin,
// settling for at most 0.3 s, discharging 20% of the mass or for 0.3 s; a flow that stops for
// 0.1 s with a particle over the outlet is a jam.
Keys base_keys() {
  return {
      {"name", "wet-stability"},
      {"seed", "1"},
      {"particles.count", "200"},
      {"particles.diameter_m", "2.24e-3"},
      {"particles.density_kg_m3", "2500"},
      {"material.contact_model", "hertz_mindlin"},
      {"material.youngs_modulus_pa", "5.0e7"},
      {"material.particle_particle.restitution", "0.94"},
      {"material.particle_particle.friction", "0.2"},
      {"material.particle_wall.restitution", "0.90"},
      {"material.particle_wall.friction", "0.2"},
      {"hopper.bin_width_m", "0.0448"},
      {"hopper.bin_height_m", "0.03"},
      {"hopper.outlet_width_m", "0.01344"},
      {"hopper.half_angle_deg", "90"},
      {"hopper.thickness_m", "5.6e-3"},
      {"liquid.surface_tension_n_m", "0.072"},
      {"liquid.contact_angle_deg", "0"},
      {"liquid.content", "0.01"},
      {"liquid.viscosity_pa_s", "1.0e-3"},
      {"liquid.min_gap_m", "2.24e-5"},
      {"fill.max_settle_time_s", "0.3"},
      {"discharge.end_mass_fraction", "0.2"},
      {"discharge.max_time_s", "0.3"},
      {"discharge.jam_time_s", "0.1"},
  };
}

// Block-style YAML of dotted keys, as a user would write the file.
struct YamlNode {
  std::string name, value;
  std::vector<YamlNode> children;
};

void emit(const YamlNode& node, const std::string& indent, std::string& out) {
  for (const YamlNode& child : node.children) {
    if (child.children.empty()) {
      out += indent + child.name + ": " + child.value + "\n";
    } else {
      out += indent + child.name + ":\n";
      emit(child, indent + "  ", out);
    }
  }
}

std::string to_yaml(const Keys& keys) {
  YamlNode root;
  for (const auto& [key, value] : keys) {
    YamlNode* node = &root;
    std::size_t start = 0;
    while (true) {
      const std::size_t dot = key.find('.', start);
      const std::string part = key.substr(start, dot == std::string::npos ? dot : dot - start);
      YamlNode* next = nullptr;
      for (YamlNode& child : node->children) {
        if (child.name == part) next = &child;
      }
      if (!next) {
        node->children.push_back({part, "", {}});
        next = &node->children.back();
      }
      node = next;
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    node->value = value;
  }
  std::string out;
  emit(root, "", out);
  return out;
}

std::string dry() {
  return "<dry>";
}  // marker: remove every liquid.* key

Keys apply(const Changes& changes) {
  Keys keys = base_keys();
  for (const auto& [key, value] : changes) {
    if (key == dry()) {
      std::erase_if(keys, [](const auto& kv) { return kv.first.rfind("liquid.", 0) == 0; });
    } else if (value.empty()) {
      keys.erase(key);
    } else {
      keys[key] = value;
    }
  }
  return keys;
}

// runs: completed or jammed; jams: must end jammed; refused: by the scene validation.
enum class Expect { runs, jams, refused };

// A number the message must give, found after its label, to four significant digits.
struct Number {
  std::string label;
  double value;
};

struct SceneCase {
  std::string name;
  Changes changes;
  Expect expect;
  // refused: parts of the joined errors; runs: parts of the joined warnings (none: no warning).
  std::vector<std::string> parts;
  std::vector<Number> numbers;  // refused: the numbers the message must give
};

std::ostream& operator<<(std::ostream& os, const SceneCase& c) {
  return os << c.name;
}

std::string text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

const char* kSqueeze = "not below the squeeze-film limit m*/c = ";
const char* kPeriodic = "is not above the interaction range d_max + bridge rupture distance = ";
const char* kContactWarning =
    "liquid.contact_angle_deg: %s deg is outside the small contact angles the Mikami regression";

std::string contact_warning(const char* angle) {
  char buffer[200];
  std::snprintf(buffer, sizeof buffer, kContactWarning, angle);
  return buffer;
}

std::vector<SceneCase> scene_cases() {
  const double d = kDiameter;
  const double t_r = rayleigh_time();
  const std::string thin = "2.688e-3";  // T = 1.2 d, periodic
  std::vector<SceneCase> c;
  // Bond number 0 (dry) to 300 at V/V_p = 0.01, eta = 1e-3 Pa s. Bo = 3.5 is water (the base).
  c.push_back({"Bo_0_dry", {{dry(), ""}}, Expect::runs, {}, {}});
  c.push_back({"Bo_0_given_refused",
               {{"liquid.surface_tension_n_m", ""}, {"liquid.bond_number", "0"}},
               Expect::refused,
               {"liquid.bond_number: 0 is outside the allowed range (0, 100000]"},
               {}});
  for (const char* bo : {"1", "10", "100", "300"}) {
    c.push_back({std::string("Bo_") + bo,
                 {{"liquid.surface_tension_n_m", ""}, {"liquid.bond_number", bo}},
                 Expect::runs,
                 {},
                 {}});
  }
  c.push_back({"Bo_3_5_water_base_beta_0", {}, Expect::runs, {}, {}});
  // Liquid content V/R^3 from 1e-5 to 0.1, and V/V_p = 0.1 (V/R^3 = 0.42). A periodic
  // thickness must exceed d + h_rupture: the base 2.5 d always does (h_rupture <= 1.26 R); a
  // 1.2 d slab (one particle thick, every neighbour seen through two images) holds V/R^3 = 1e-3
  // (2.352 mm < 2.688 mm) but not 0.1 (2.760 mm).
  for (const auto& [name, ratio] : std::vector<std::pair<std::string, std::string>>{
           {"VR3_1em5", "1e-5"}, {"VR3_1em3", "1e-3"}, {"VR3_0_1", "0.1"}}) {
    c.push_back(
        {name, {{"liquid.content", ""}, {"liquid.volume_ratio", ratio}}, Expect::runs, {}, {}});
  }
  // Past the study's liquid contents (V/V_p > 0.05): a warning, and it still runs.
  c.push_back({"content_0_1_VR3_0_42_warns",
               {{"liquid.content", "0.1"}},
               Expect::runs,
               {"liquid.content: V/V_p = 0.1 is above the study's 0.05"},
               {}});
  c.push_back(
      {"VR3_1em3_thin_periodic_1_2d",
       {{"liquid.content", ""}, {"liquid.volume_ratio", "1e-3"}, {"hopper.thickness_m", thin}},
       Expect::runs,
       {},
       {}});
  c.push_back(
      {"VR3_0_1_thin_periodic_1_2d_refused",
       {{"liquid.content", ""}, {"liquid.volume_ratio", "0.1"}, {"hopper.thickness_m", thin}},
       Expect::refused,
       {"hopper.thickness_m: 0.002688 m ", kPeriodic},
       {{kPeriodic, interaction_range(0.1, 0)}}});
  // Contact angle 0 to 80 deg at the base thickness; a warning above 40 deg.
  c.push_back({"beta_40deg", {{"liquid.contact_angle_deg", "40"}}, Expect::runs, {}, {}});
  c.push_back({"beta_60deg_warns",
               {{"liquid.contact_angle_deg", "60"}},
               Expect::runs,
               {contact_warning("60")},
               {}});
  c.push_back({"beta_80deg_warns",
               {{"liquid.contact_angle_deg", "80"}},
               Expect::runs,
               {contact_warning("80")},
               {}});
  // h_rupture grows with beta: at 80 deg the 1.2 d slab is too thin (2.901 mm > 2.688 mm).
  c.push_back({"beta_80deg_thin_periodic_1_2d_refused",
               {{"liquid.contact_angle_deg", "80"}, {"hopper.thickness_m", thin}},
               Expect::refused,
               {"hopper.thickness_m: 0.002688 m ", kPeriodic},
               {{kPeriodic, interaction_range(kVolumeRatio, 80)}}});
  // Viscosity 0 to 1 Pa s at h_min = d/100 and the default fraction 0.2: the squeeze-film limit
  // (13.9 us at 1 Pa s) stays above dt = 8.66 us, so every one runs.
  for (const auto& [name, eta] : std::vector<std::pair<std::string, std::string>>{
           {"eta_0", "0"}, {"eta_1em3", "1e-3"}, {"eta_0_1", "0.1"}, {"eta_1", "1"}}) {
    c.push_back({name, {{"liquid.viscosity_pa_s", eta}}, Expect::runs, {}, {}});
  }
  // Both sides of the squeeze-film limit: at eta = 1 Pa s and h_min = d/200 it is 6.97 us, a
  // fraction 0.1608 of the Rayleigh time (below the Hertz cap 0.4, so it is the binding limit).
  c.push_back({"eta_1_hmin_d200_fraction_0_08_half_limit",
               {{"liquid.viscosity_pa_s", "1"},
                {"liquid.min_gap_m", text(d / 200)},
                {"numerics.time_step_fraction", "0.08"}},
               Expect::runs,
               {},
               {}});
  c.push_back({"eta_1_hmin_d200_fraction_0_16_below_limit",
               {{"liquid.viscosity_pa_s", "1"},
                {"liquid.min_gap_m", text(d / 200)},
                {"numerics.time_step_fraction", "0.16"}},
               Expect::runs,
               {},
               {}});
  c.push_back({"eta_1_hmin_d200_fraction_0_17_above_limit_refused",
               {{"liquid.viscosity_pa_s", "1"},
                {"liquid.min_gap_m", text(d / 200)},
                {"numerics.time_step_fraction", "0.17"}},
               Expect::refused,
               {"numerics.time_step_fraction: 0.17 gives dt = ", kSqueeze, "use a fraction below "},
               {{"gives dt = ", 0.17 * t_r},
                {kSqueeze, squeeze_limit(1, d / 200)},
                {"use a fraction below ", squeeze_limit(1, d / 200) / t_r}}});
  // Asperity height h_min from d/1e4 to d/10, with water (eta = 1e-3: all run) and with
  // eta = 1 Pa s (d/1e4 and d/1e3 refused at the default fraction; d/100 is eta_1 above).
  for (const auto& [name, divisor] : std::vector<std::pair<std::string, double>>{
           {"hmin_d1e4_eta_1em3", 1e4}, {"hmin_d1e3_eta_1em3", 1e3}, {"hmin_d10_eta_1em3", 10}}) {
    c.push_back({name, {{"liquid.min_gap_m", text(d / divisor)}}, Expect::runs, {}, {}});
  }
  for (const auto& [name, divisor] : std::vector<std::pair<std::string, double>>{
           {"hmin_d1e4_eta_1_refused", 1e4}, {"hmin_d1e3_eta_1_refused", 1e3}}) {
    c.push_back({name,
                 {{"liquid.viscosity_pa_s", "1"}, {"liquid.min_gap_m", text(d / divisor)}},
                 Expect::refused,
                 {"numerics.time_step_fraction: 0.2 gives dt = ", kSqueeze},
                 {{"gives dt = ", 0.2 * t_r},
                  {kSqueeze, squeeze_limit(1, d / divisor)},
                  {"use a fraction below ", squeeze_limit(1, d / divisor) / t_r}}});
  }
  c.push_back({"hmin_d10_eta_1",
               {{"liquid.viscosity_pa_s", "1"}, {"liquid.min_gap_m", text(d / 10)}},
               Expect::runs,
               {},
               {}});
  // The largest fraction the selector allows (Hertz 0.4) with water, and just above it.
  c.push_back(
      {"fraction_0_40_hertz_cap", {{"numerics.time_step_fraction", "0.4"}}, Expect::runs, {}, {}});
  c.push_back({"fraction_0_41_above_cap_refused",
               {{"numerics.time_step_fraction", "0.41"}},
               Expect::refused,
               {"numerics.time_step_fraction: 0.41 gives dt = ", "above the stability limit ",
                "(fraction at most 0.4 of the Rayleigh time "},
               {{"gives dt = ", 0.41 * t_r},
                {"above the stability limit ", 0.4 * t_r},
                {"of the Rayleigh time ", t_r}}});
  return c;
}

// The dry knobs over their ranges (the speed-accuracy issue's matrix). The base is the same
// scene without liquid.
std::vector<SceneCase> dry_scene_cases() {
  const double t_r = rayleigh_time();
  auto dry_case = [](std::string name, Changes changes, Expect expect,
                     std::vector<std::string> parts = {}, std::vector<Number> numbers = {}) {
    changes.insert(changes.begin(), {dry(), ""});
    return SceneCase{std::move(name), std::move(changes), expect, std::move(parts),
                     std::move(numbers)};
  };
  std::vector<SceneCase> c;
  // Real glass: dt is 0.2 of a Rayleigh time 1/sqrt(63e9 / 5e7) = 1/35.5 of the softened one,
  // 0.244 us; 0.13 s of simulated time keeps the case to seconds.
  c.push_back(dry_case("E_63GPa_real_glass",
                       {{"material.youngs_modulus_pa", "6.3e10"},
                        {"fill.max_settle_time_s", "0.08"},
                        {"discharge.max_time_s", "0.05"}},
                       Expect::runs));
  // Heavy softening: the fill's impacts press 1 MPa beads 3% of d into each other (measured).
  c.push_back(dry_case("E_1MPa_softened", {{"material.youngs_modulus_pa", "1e6"}}, Expect::runs));
  // Restitution and friction of both pairs (particle-particle and particle-wall) at their ends.
  for (const auto& [name, property, value] :
       std::vector<std::tuple<std::string, std::string, std::string>>{
           {"restitution_0_05", "restitution", "0.05"},
           {"restitution_0_99", "restitution", "0.99"},
           {"friction_0", "friction", "0"},
           {"friction_1_5", "friction", "1.5"}}) {
    c.push_back(dry_case(name,
                         {{"material.particle_particle." + property, value},
                          {"material.particle_wall." + property, value}},
                         Expect::runs));
  }
  c.push_back(
      dry_case("fraction_0_40_hertz_cap", {{"numerics.time_step_fraction", "0.4"}}, Expect::runs));
  c.push_back(dry_case(
      "fraction_0_41_above_cap_refused", {{"numerics.time_step_fraction", "0.41"}}, Expect::refused,
      {"numerics.time_step_fraction: 0.41 gives dt = ", "above the stability limit ",
       "(fraction at most 0.4 of the Rayleigh time "},
      {{"gives dt = ", 0.41 * t_r},
       {"above the stability limit ", 0.4 * t_r},
       {"of the Rayleigh time ", t_r}}));
  // An outlet of 1.5 d: a three-particle arch closes it (Beverloo's k d is about 1.5 d).
  c.push_back(dry_case("outlet_1_5d_jams", {{"hopper.outlet_width_m", "3.36e-3"}}, Expect::jams));
  c.push_back(dry_case("single_particle", {{"particles.count", "1"}}, Expect::runs));
  c.push_back(dry_case("count_above_limit_refused", {{"particles.count", "2000001"}},
                       Expect::refused,
                       {"particles.count: 2000001 is outside the allowed range [1, 2000000]"}));
  return c;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string all;
  for (const std::string& line : lines) all += line + "\n";
  return all;
}

// The number written right after label in message.
std::optional<double> number_after(const std::string& message, const std::string& label) {
  const std::size_t at = message.find(label);
  if (at == std::string::npos) return std::nullopt;
  const char* start = message.c_str() + at + label.size();
  char* end = nullptr;
  const double value = std::strtod(start, &end);
  if (end == start) return std::nullopt;
  return value;
}

class Scene : public ::testing::TestWithParam<SceneCase> {};

TEST_P(Scene, RunsStablyOrIsRefusedWithTheNumbers) {
  const SceneCase& c = GetParam();
  const std::string yaml = to_yaml(apply(c.changes));
  const hopper::SceneFileResult file = hopper::read_scene_text(yaml, c.name + ".yaml");
  const std::string errors = joined(file.errors);
  const std::string warnings = joined(file.warnings);

  if (c.expect == Expect::refused) {
    ASSERT_FALSE(file.scene.has_value()) << "accepted, expected a refusal:\n" << yaml;
    for (const std::string& part : c.parts) EXPECT_THAT(errors, HasSubstr(part));
    for (const Number& n : c.numbers) {
      const auto value = number_after(errors, n.label);
      ASSERT_TRUE(value.has_value()) << "no number after '" << n.label << "' in\n" << errors;
      EXPECT_NEAR(*value, n.value, 1e-3 * std::abs(n.value)) << n.label << " in\n" << errors;
    }
    std::cout << "[stability] " << c.name << ": refused: " << errors;
    return;
  }

  ASSERT_TRUE(file.scene.has_value()) << errors << yaml;
  if (c.parts.empty()) {
    EXPECT_TRUE(file.warnings.empty()) << warnings;
  } else {
    for (const std::string& part : c.parts) EXPECT_THAT(warnings, HasSubstr(part));
  }
  const dem::Scene& scene = *file.scene;
  const dem::RunResult result = dem::Simulation(scene).run();
  EXPECT_NE(result.status, dem::RunStatus::diverged) << result.message;
  if (c.expect == Expect::jams) {
    EXPECT_EQ(result.status, dem::RunStatus::jammed) << dem::to_string(result.status);
  } else {
    EXPECT_TRUE(result.status == dem::RunStatus::completed ||
                result.status == dem::RunStatus::jammed)
        << dem::to_string(result.status) << ": " << result.message;
  }
  EXPECT_TRUE(std::isfinite(result.max_overlap_fraction));
  EXPECT_LT(result.max_overlap_fraction, scene.numerics.max_overlap_fraction);
  EXPECT_EQ(result.particles, scene.particles.count);
  if (scene.liquid.wet) {
    EXPECT_GT(result.max_bridges, 0) << "a wet scene whose particles never formed a bridge";
  } else {
    EXPECT_EQ(result.max_bridges, 0);
  }
  std::cout << "[stability] " << c.name << ": " << dem::to_string(result.status) << " ("
            << dem::to_string(result.end_reason) << "), dt " << result.time_step_s << " s, Bo "
            << scene.liquid.bond_number << ", max overlap " << result.max_overlap_fraction
            << " d, settled max overlap " << result.settled_max_overlap_fraction
            << " d, discharged " << result.discharged_particles << "/" << result.particles << " in "
            << result.discharge_time_s << " s, bridges at gate " << result.bridges_at_gate_opening
            << ", wall " << result.wall_s << " s" << (warnings.empty() ? "" : "; warning: ")
            << warnings << (warnings.empty() ? "\n" : "");
}

template <class Case>
std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  return info.param.name;
}

INSTANTIATE_TEST_SUITE_P(WetStability, Scene, ::testing::ValuesIn(scene_cases()),
                         case_name<SceneCase>);

INSTANTIATE_TEST_SUITE_P(DryStability, Scene, ::testing::ValuesIn(dry_scene_cases()),
                         case_name<SceneCase>);

// The limits the matrix straddles are where the table says: at the default fraction dt = 8.66
// us; the squeeze-film limit at eta = 1 Pa s and h_min = d/200 is a fraction 0.1608 of t_R.
TEST(WetStabilityLimits, TableStraddlesTheSelectorsLimits) {
  const auto file =
      hopper::read_scene_text(to_yaml(apply({{"liquid.viscosity_pa_s", "1"},
                                             {"liquid.min_gap_m", text(kDiameter / 200)},
                                             {"numerics.time_step_fraction", "0.1"}})),
                              "limits.yaml");
  ASSERT_TRUE(file.scene.has_value()) << joined(file.errors);
  const dem::Scene& scene = *file.scene;
  const double t_r = dem::time_step_s(scene) / scene.numerics.time_step_fraction;
  EXPECT_NEAR(t_r, rayleigh_time(), 1e-9 * t_r);
  EXPECT_NEAR(dem::viscous_time_step_limit_s(scene), squeeze_limit(1, kDiameter / 200),
              1e-9 * squeeze_limit(1, kDiameter / 200));
  const double limit_fraction = dem::viscous_time_step_limit_s(scene) / t_r;
  EXPECT_GT(limit_fraction, 0.16);
  EXPECT_LT(limit_fraction, 0.17);
  EXPECT_LT(limit_fraction, dem::max_time_step_fraction(dem::ContactModel::hertz_mindlin));
  // eta = 1 Pa s at h_min = d/100 (the eta_1 case) is allowed at the default fraction 0.2, and
  // with h_min = d/1000 it is not.
  EXPECT_GT(squeeze_limit(1, kDiameter / 100), 0.2 * rayleigh_time());
  EXPECT_LT(squeeze_limit(1, kDiameter / 1000), 0.2 * rayleigh_time());
  // The periodic thickness 2.5 d holds every liquid content the schema accepts (V/R^3 <= 2,
  // V/V_p <= 0.5) at beta < 90 deg; the 1.2 d slab holds V/R^3 = 1e-3 but not 0.1, nor
  // V/V_p = 0.01 at 80 deg.
  EXPECT_LT(interaction_range(4 * std::numbers::pi / 3 * 0.5, 90), 2.5 * kDiameter);
  EXPECT_LT(interaction_range(1e-3, 0), 1.2 * kDiameter);
  EXPECT_GT(interaction_range(0.1, 0), 1.2 * kDiameter);
  EXPECT_GT(interaction_range(kVolumeRatio, 80), 1.2 * kDiameter);
}

// ---------------------------------------------------------------------------------------------
// Bound states in a bare ParticleSystem

struct BoundCase {
  std::string name;
  bool wall;             // a particle on a floor (else two equal particles)
  double initial_gap_m;  // surface gap at release: 0 is exactly touching, < 0 overlapping
  double gravity_m_s2;   // along -z
  double surface_tension_n_m;
  double viscosity_pa_s;
  double min_gap_m;
  double time_step_s;
  std::int64_t steps;
  double volume_ratio = kVolumeRatio;  // V/R^3
  double contact_angle_deg = 0;
};

std::ostream& operator<<(std::ostream& os, const BoundCase& c) {
  return os << c.name;
}

std::vector<BoundCase> bound_cases() {
  const double dt = 0.2 * rayleigh_time();  // the scene default, 8.66 us
  const double h_min = kDiameter / 100;
  // Bo = 100 on these beads: gamma = 100 * 2 R^2 rho g / 3.
  const double gamma_bo100 = 100 * 2 * kRadius * kRadius * kDensity * kGravity / 3;
  const double gamma_bo300 = 3 * gamma_bo100;
  return {
      // Released exactly touching (h = 0): docs/physics.md, Wet cohesion says a bridge forms at h
      // <= 0.
      {"pair_exactly_touching_water", false, 0, 0, kWater, 1e-3, h_min, dt, 20000},
      {"wall_exactly_touching_no_gravity", true, 0, 0, kWater, 1e-3, h_min, dt, 20000},
      {"wall_exactly_touching_gravity", true, 0, kGravity, kWater, 1e-3, h_min, dt, 20000},
      // Released at a 1 nm overlap: the bridge forms at once.
      {"pair_overlap_1nm_water", false, -1e-9, 0, kWater, 1e-3, h_min, dt, 20000},
      {"pair_overlap_1nm_inviscid", false, -1e-9, 0, kWater, 0, h_min, dt, 20000},
      {"pair_overlap_1nm_Bo_100", false, -1e-9, 0, gamma_bo100, 1e-3, h_min, dt, 20000},
      {"pair_overlap_1nm_Bo_300", false, -1e-9, 0, gamma_bo300, 1e-3, h_min, dt, 20000},
      {"pair_overlap_1nm_eta_1", false, -1e-9, 0, kWater, 1, h_min, dt, 20000},
      {"pair_overlap_1nm_VR3_1em5", false, -1e-9, 0, kWater, 1e-3, h_min, dt, 20000, 1e-5},
      {"pair_overlap_1nm_VR3_0_1", false, -1e-9, 0, kWater, 1e-3, h_min, dt, 20000, 0.1},
      {"pair_overlap_1nm_beta_80deg", false, -1e-9, 0, kWater, 1e-3, h_min, dt, 20000, kVolumeRatio,
       80},
      {"wall_overlap_1nm_no_gravity", true, -1e-9, 0, kWater, 1e-3, h_min, dt, 20000},
      {"wall_overlap_1nm_gravity_Bo_100", true, -1e-9, kGravity, gamma_bo100, 1e-3, h_min, dt,
       20000},
      {"wall_overlap_1nm_gravity_Bo_300", true, -1e-9, kGravity, gamma_bo300, 1e-3, h_min, dt,
       20000},
      {"wall_overlap_1nm_gravity_beta_80deg", true, -1e-9, kGravity, kWater, 1e-3, h_min, dt, 20000,
       kVolumeRatio, 80},
      // The largest step the selector allows (0.4 t_R) with water.
      {"wall_overlap_1nm_gravity_fraction_0_4", true, -1e-9, kGravity, kWater, 1e-3, h_min, 2 * dt,
       20000},
      // The squeeze film at 90% of its limit m*/c (eta = 1 Pa s: 13.9 us) as the time step.
      {"wall_gravity_eta_1_dt_0_9_of_squeeze_limit", true, 0, kGravity, kWater, 1, h_min,
       0.9 * squeeze_limit(1, h_min), 20000},
  };
}

class BoundState : public ::testing::TestWithParam<BoundCase> {};

TEST_P(BoundState, SettlesAtTheHertzOverlapUnderTheBridge) {
  const BoundCase& c = GetParam();
  dem::SystemConfig config;
  config.youngs_modulus_pa = kYoungs;
  config.poisson_ratio = kPoisson;
  config.particle_particle = {0.94, 0.2, 0};
  config.particle_wall = {0.90, 0.2, 0};
  config.liquid.surface_tension_n_m = c.surface_tension_n_m;
  const double beta = c.contact_angle_deg * std::numbers::pi / 180;
  config.liquid.contact_angle_rad = beta;
  config.liquid.bridge_volume_m3 = c.volume_ratio * kRadius * kRadius * kRadius;
  config.liquid.reference_radius_m = kRadius;
  config.liquid.viscosity_pa_s = c.viscosity_pa_s;
  config.liquid.min_gap_m = c.min_gap_m;
  config.gravity_m_s2 = c.gravity_m_s2;
  config.time_step_s = c.time_step_s;
  config.neighbor_skin_m = 0.2 * kDiameter;
  config.domain = {{-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01}};
  config.max_overlap_fraction = 0.05;
  if (c.wall) config.segment_walls = {{-0.01, 0, 0.01, 0}};  // the floor z = 0, normal +z

  const double e_star = kYoungs / (2 * (1 - kPoisson * kPoisson));
  const double mass = particle_mass();
  double bridge_force = 0, effective_radius = 0;
  dem::ParticleSystem system(config);
  if (c.wall) {
    system.add_particle({0, 0, kRadius + c.initial_gap_m}, {}, kRadius, kDensity);
    const auto k = dem::MikamiCoefficients::sphere_wall(c.volume_ratio, beta);
    bridge_force = std::numbers::pi * c.surface_tension_n_m * kRadius * (std::exp(k.b) + k.c);
    effective_radius = kRadius;
  } else {
    const double half = kRadius + 0.5 * c.initial_gap_m;
    system.add_particle({-half, 0, 0}, {}, kRadius, kDensity);
    system.add_particle({half, 0, 0}, {}, kRadius, kDensity);
    // Equal spheres: Mikami's R = 2 R* = R.
    const auto k = dem::MikamiCoefficients::sphere_sphere(c.volume_ratio, beta);
    bridge_force = std::numbers::pi * c.surface_tension_n_m * kRadius * (std::exp(k.b) + k.c);
    effective_radius = 0.5 * kRadius;
  }
  // Hertz overlap under the bridge force (plus the weight on a floor).
  const double load = bridge_force + (c.wall ? mass * c.gravity_m_s2 : 0);
  const double hertz_overlap =
      std::pow(load / ((4.0 / 3.0) * e_star * std::sqrt(effective_radius)), 2.0 / 3.0);
  // Released at rest at delta = 0 under a constant load F, an undamped Hertz spring is fastest at
  // delta_eq, with KE = F delta_eq - (2/5) F delta_eq = 0.6 F delta_eq: the kinetic energy's bound
  // (5% for integration error); damping only lowers it.
  const double energy_bound = 1.05 * 0.6 * load * hertz_overlap;

  auto overlap = [&] {
    if (c.wall) return kRadius - system.z()[0];
    const double dx = system.x()[1] - system.x()[0], dy = system.y()[1] - system.y()[0],
                 dz = system.z()[1] - system.z()[0];
    return 2 * kRadius - std::sqrt(dx * dx + dy * dy + dz * dz);
  };

  system.advance(1);
  ASSERT_EQ(system.bridge_count(), 1)
      << "no bridge formed between surfaces released at gap " << c.initial_gap_m
      << " m (docs/physics.md, Wet cohesion: a bridge "
      << "forms when h <= 0)";
  // The kinetic energy every 10 steps (the contact oscillates with a period of about 60 steps);
  // health and the overlap every 1000.
  double max_kinetic = system.kinetic_energy_j(), previous_overlap = overlap();
  const std::int64_t chunk = 1000, sample = 10;
  for (std::int64_t done = 1; done < c.steps; done += sample) {
    system.advance(std::min(sample, c.steps - done));
    const double kinetic = system.kinetic_energy_j();
    ASSERT_TRUE(std::isfinite(kinetic)) << "step " << system.steps_taken();
    max_kinetic = std::max(max_kinetic, kinetic);
    if ((done + sample) % chunk == 1 || done + sample >= c.steps) {
      const auto issue = system.check_health();
      ASSERT_FALSE(issue.has_value()) << "step " << issue->step << ": " << issue->quantity;
      previous_overlap = overlap();
    }
  }
  system.advance(chunk);
  const double final_overlap = overlap();
  const double final_kinetic = system.kinetic_energy_j();
  EXPECT_LE(max_kinetic, energy_bound) << "kinetic energy above what the bridge can give";
  EXPECT_EQ(system.bridge_count(), 1) << "the bridge broke: not a bound state";
  // Converged: the overlap no longer moves and the kinetic energy has died away.
  EXPECT_NEAR(final_overlap, previous_overlap, 1e-3 * hertz_overlap);
  EXPECT_LT(final_kinetic, 1e-6 * energy_bound);
  EXPECT_NEAR(final_overlap, hertz_overlap, 0.02 * hertz_overlap)
      << "bridge force " << bridge_force << " N, load " << load << " N";
  EXPECT_LT(system.max_overlap_fraction_seen(), config.max_overlap_fraction);
  // Two free particles stay at rest as a pair: no drift of the centre of mass.
  if (!c.wall) {
    EXPECT_NEAR(system.x()[0] + system.x()[1], 0, 1e-12);
  }
  std::cout << "[stability] " << c.name << ": bridges " << system.bridge_count() << ", overlap "
            << final_overlap << " m vs Hertz " << hertz_overlap << " m ("
            << (final_overlap / hertz_overlap - 1) * 100 << "%), max KE " << max_kinetic
            << " J (bound " << energy_bound << " J), final KE " << final_kinetic
            << " J, max overlap fraction " << system.max_overlap_fraction_seen() << "\n";
}

INSTANTIATE_TEST_SUITE_P(WetStability, BoundState, ::testing::ValuesIn(bound_cases()),
                         case_name<BoundCase>);

}  // namespace
