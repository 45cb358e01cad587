// Sweep expansion (proto/wire/sweep_expansion.hpp): a base scene and its axes become the jobs, in
// a fixed order, each validated by the solver's schema; the axes themselves, the server's limits
// and the alternative keys (Bond number or surface tension, content or volume ratio) are checked,
// and each distinct problem is reported once. Also the scene hash that keys jobs and results.
#include "wire/sweep_expansion.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <openssl/evp.h>

#include <cctype>
#include <map>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "dem/scene.hpp"
#include "hopper/v1/service.pb.h"
#include "minimal_scene.hpp"
#include "wire/scene_codec.hpp"
#include "wire/scene_hash.hpp"

namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;
using ::testing::SizeIs;
using ::testing::StartsWith;

using Parameters = std::vector<std::pair<std::string, double>>;

dem::RawScene minimal_keys() {
  return hopper_test::minimal_scene_keys();
}

dem::RawScene wet_keys() {
  dem::RawScene keys = minimal_keys();
  keys["liquid.bond_number"] = "1";
  keys["liquid.volume_ratio"] = "0.01";
  keys["liquid.viscosity_pa_s"] = "0";
  return keys;
}

// "key: message" lines, to show in a failure (gtest would print a FieldError as raw bytes).
std::string text_of(const std::vector<dem::FieldError>& errors) {
  std::string text;
  for (const dem::FieldError& error : errors) text += error.key + ": " + error.message + "\n";
  return text;
}

hopper::v1::Scene scene_of(const dem::RawScene& keys) {
  hopper::v1::Scene scene;
  const std::vector<dem::FieldError> errors = wire::scene_from_keys(keys, scene);
  EXPECT_THAT(errors, IsEmpty()) << text_of(errors);
  return scene;
}

hopper::v1::Axis axis(const std::string& key, const std::vector<double>& values) {
  hopper::v1::Axis a;
  a.set_key(key);
  for (double v : values) a.add_values(v);
  return a;
}

hopper::v1::SweepSpec spec_of(const dem::RawScene& base, const std::vector<hopper::v1::Axis>& axes,
                              hopper::v1::Combination combination = hopper::v1::GRID) {
  hopper::v1::SweepSpec spec;
  spec.set_name("test sweep");
  *spec.mutable_base() = scene_of(base);
  for (const hopper::v1::Axis& a : axes) *spec.add_axes() = a;
  spec.set_combination(combination);
  return spec;
}

wire::SweepExpansion expand(const hopper::v1::SweepSpec& spec, wire::SweepLimits limits = {}) {
  return wire::expand_sweep(spec, limits);
}

std::vector<std::string> keys_of(const std::vector<dem::FieldError>& errors) {
  std::vector<std::string> keys;
  for (const dem::FieldError& error : errors) keys.push_back(error.key);
  return keys;
}

bool has_liquid_key(const hopper::v1::Scene& scene) {
  for (const auto& [key, text] : wire::scene_to_keys(scene)) {
    if (key.rfind("liquid.", 0) == 0) return true;
  }
  return false;
}

// ---------------------------------------------------------------------------------------------
// Combinations

// GRID: every combination, the last axis varying fastest, each job carrying its values in axis
// order, a scene with them and that scene resolved and hashed.
TEST(SweepExpansionGrid, TwoByThreeGivesSixJobsLastAxisFastest) {
  const wire::SweepExpansion out =
      expand(spec_of(minimal_keys(), {axis("hopper.outlet_width_m", {0.008, 0.012}),
                                      axis("hopper.half_angle_deg", {30, 45, 60})}));
  ASSERT_THAT(out.errors, IsEmpty()) << text_of(out.errors);
  EXPECT_FALSE(out.over_limit);
  ASSERT_THAT(out.jobs, SizeIs(6));
  const std::vector<std::pair<double, double>> expected = {{0.008, 30}, {0.008, 45}, {0.008, 60},
                                                           {0.012, 30}, {0.012, 45}, {0.012, 60}};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE("job " + std::to_string(i));
    const wire::ExpandedJob& job = out.jobs[i];
    const auto [outlet, angle] = expected[i];
    EXPECT_EQ(job.index, static_cast<int>(i));
    EXPECT_EQ(job.parameters,
              (Parameters{{"hopper.outlet_width_m", outlet}, {"hopper.half_angle_deg", angle}}));
    EXPECT_EQ(job.scene.hopper().outlet_width_m(), outlet);
    EXPECT_EQ(job.scene.hopper().half_angle_deg(), angle);
    EXPECT_EQ(job.resolved.hopper.outlet_width_m, outlet);
    EXPECT_EQ(job.resolved.hopper.half_angle_deg, angle);
    // The rest of the base is carried unchanged.
    EXPECT_EQ(job.scene.particles().count(), 100);
    EXPECT_EQ(job.resolved.hopper.bin_width_m, 0.04);
    EXPECT_EQ(job.scene_hash, wire::scene_hash(job.resolved));
  }
}

// UNSPECIFIED is documented as GRID.
TEST(SweepExpansionGrid, UnspecifiedCombinationIsAGrid) {
  const wire::SweepExpansion out = expand(spec_of(
      minimal_keys(),
      {axis("hopper.outlet_width_m", {0.008, 0.012}), axis("hopper.half_angle_deg", {30, 45})},
      hopper::v1::COMBINATION_UNSPECIFIED));
  ASSERT_THAT(out.errors, IsEmpty()) << text_of(out.errors);
  EXPECT_THAT(out.jobs, SizeIs(4));
}

// No axes: one job, the base itself, with no parameters.
TEST(SweepExpansionGrid, NoAxesGivesTheBaseAsOneJob) {
  const wire::SweepExpansion out = expand(spec_of(minimal_keys(), {}));
  ASSERT_THAT(out.errors, IsEmpty()) << text_of(out.errors);
  ASSERT_THAT(out.jobs, SizeIs(1));
  EXPECT_THAT(out.jobs[0].parameters, IsEmpty());
  EXPECT_EQ(out.jobs[0].scene.SerializeAsString(), scene_of(minimal_keys()).SerializeAsString());
}

// LIST zips the axes: job i takes the i-th value of every axis.
TEST(SweepExpansionList, ListZipsTheAxes) {
  const wire::SweepExpansion out =
      expand(spec_of(minimal_keys(),
                     {axis("hopper.outlet_width_m", {0.008, 0.01, 0.012}),
                      axis("hopper.half_angle_deg", {30, 45, 60})},
                     hopper::v1::LIST));
  ASSERT_THAT(out.errors, IsEmpty()) << text_of(out.errors);
  ASSERT_THAT(out.jobs, SizeIs(3));
  EXPECT_EQ(out.jobs[0].parameters,
            (Parameters{{"hopper.outlet_width_m", 0.008}, {"hopper.half_angle_deg", 30}}));
  EXPECT_EQ(out.jobs[1].parameters,
            (Parameters{{"hopper.outlet_width_m", 0.01}, {"hopper.half_angle_deg", 45}}));
  EXPECT_EQ(out.jobs[2].parameters,
            (Parameters{{"hopper.outlet_width_m", 0.012}, {"hopper.half_angle_deg", 60}}));
  EXPECT_EQ(out.jobs[2].resolved.hopper.outlet_width_m, 0.012);
  EXPECT_EQ(out.jobs[2].resolved.hopper.half_angle_deg, 60);
}

TEST(SweepExpansionList, UnequalLengthsAreRefusedNamingBothAxes) {
  const wire::SweepExpansion out =
      expand(spec_of(minimal_keys(),
                     {axis("hopper.outlet_width_m", {0.008, 0.01, 0.012}),
                      axis("hopper.half_angle_deg", {30, 45})},
                     hopper::v1::LIST));
  EXPECT_THAT(out.jobs, IsEmpty());
  EXPECT_FALSE(out.over_limit);
  ASSERT_THAT(out.errors, SizeIs(1));
  EXPECT_EQ(out.errors[0].key, "axes");
  EXPECT_THAT(out.errors[0].message, HasSubstr("hopper.outlet_width_m has 3"));
  EXPECT_THAT(out.errors[0].message, HasSubstr("hopper.half_angle_deg 2"));
}

// ---------------------------------------------------------------------------------------------
// The axes themselves

TEST(SweepExpansionAxes, FractionalSeedOrParticleCountIsRefused) {
  for (const std::string key : {"seed", "particles.count"}) {
    SCOPED_TRACE(key);
    const wire::SweepExpansion out =
        expand(spec_of(minimal_keys(), {axis(key, {100, 150.5, 200})}));
    EXPECT_THAT(out.jobs, IsEmpty());
    ASSERT_THAT(out.errors, SizeIs(1));
    EXPECT_EQ(out.errors[0].key, "axes[0].values[1]");
    EXPECT_THAT(out.errors[0].message, HasSubstr("150.5 is not a valid " + key));
  }
}

TEST(SweepExpansionAxes, WholeSeedsGiveDistinctScenes) {
  const wire::SweepExpansion out = expand(spec_of(minimal_keys(), {axis("seed", {1, 2, 9e15})}));
  ASSERT_THAT(out.errors, IsEmpty()) << text_of(out.errors);
  ASSERT_THAT(out.jobs, SizeIs(3));
  EXPECT_EQ(out.jobs[0].scene.seed(), 1);
  EXPECT_EQ(out.jobs[2].resolved.seed, 9000000000000000);
  EXPECT_NE(out.jobs[0].scene_hash, out.jobs[1].scene_hash);
}

TEST(SweepExpansionAxes, AKeyThatIsNotAScalarOfTheSchemaIsRefused) {
  for (const char* key : {"hopper.paint_colour", "name"}) {
    const wire::SweepExpansion out = expand(spec_of(minimal_keys(), {axis(key, {1, 2})}));
    EXPECT_THAT(out.jobs, IsEmpty());
    ASSERT_THAT(out.errors, SizeIs(1));
    EXPECT_EQ(out.errors[0].key, "axes[0].key");
    EXPECT_THAT(out.errors[0].message,
                HasSubstr(std::string("'") + key +
                          "' cannot be varied; an axis varies a scalar key of the scene schema "
                          "(hopper scene-keys lists them)"));
  }
  const wire::SweepExpansion typo =
      expand(spec_of(minimal_keys(), {axis("hopper.outlet_widht_m", {0.01})}));
  ASSERT_THAT(typo.errors, SizeIs(1));
  EXPECT_THAT(typo.errors[0].message,
              HasSubstr("'hopper.outlet_widht_m' cannot be varied (did you mean "
                        "'hopper.outlet_width_m'?)"));
}

// Friction, density, a choice: any scalar key varies, each value reaching the resolved scene.
TEST(SweepExpansionAxes, AnyScalarKeyOfTheSchemaIsAnAxis) {
  const wire::SweepExpansion out = expand(
      spec_of(minimal_keys(), {axis("material.particle_particle.friction", {0.1, 0.5}),
                               axis("particles.density_kg_m3", {2500}), axis("fidelity", {0, 2})}));
  ASSERT_THAT(out.errors, IsEmpty()) << text_of(out.errors);
  ASSERT_THAT(out.jobs, SizeIs(4));
  EXPECT_EQ(out.jobs[0].resolved.material.particle_particle.friction, 0.1);
  EXPECT_EQ(out.jobs[3].resolved.material.particle_particle.friction, 0.5);
  EXPECT_EQ(out.jobs[0].resolved.particles.density_kg_m3, 2500.0);
  // fidelity 0 and 2 are fast and accurate: their time steps differ.
  EXPECT_NE(out.jobs[0].resolved.numerics.time_step_fraction,
            out.jobs[1].resolved.numerics.time_step_fraction);
  EXPECT_NE(out.jobs[0].scene_hash, out.jobs[2].scene_hash);
}

// What an axis key is (whole, named, one of two alternatives) is read from the scene schema's
// rows, where the parser reads it too.
TEST(SweepExpansion, AnAxisKeysKindIsTheSchemasRow) {
  std::map<std::string, dem::FieldDoc> rows;
  for (const dem::FieldDoc& doc : dem::scene_field_docs()) rows.emplace(doc.key, doc);
  for (const std::string& key : wire::sweep_axis_keys()) {
    ASSERT_TRUE(rows.count(key)) << key;
    EXPECT_EQ(wire::whole_number_key(key), rows.at(key).whole_number) << key;
    EXPECT_EQ(wire::axis_value_names(key), rows.at(key).choices) << key;
  }
  EXPECT_TRUE(wire::whole_number_key("seed"));
  EXPECT_TRUE(wire::whole_number_key("particles.count"));
  EXPECT_TRUE(wire::whole_number_key("hopper.thickness_boundary"));
  EXPECT_FALSE(wire::whole_number_key("hopper.outlet_width_m"));
  EXPECT_EQ(rows.at("liquid.bond_number").alternative, "liquid.surface_tension_n_m");
  EXPECT_EQ(rows.at("liquid.surface_tension_n_m").alternative, "liquid.bond_number");
  EXPECT_EQ(rows.at("liquid.content").alternative, "liquid.volume_ratio");
  EXPECT_EQ(rows.at("liquid.volume_ratio").alternative, "liquid.content");
  EXPECT_EQ(rows.at("hopper.outlet_width_m").alternative, "");
}

// The axis keys are the schema's scalar keys, no second list.
TEST(SweepExpansionAxes, AxisKeysAreTheSchemasScalarKeys) {
  std::set<std::string> scalar;
  for (const dem::FieldDoc& doc : dem::scene_field_docs()) {
    if (!doc.text) scalar.insert(doc.key);
  }
  const std::vector<std::string>& keys = wire::sweep_axis_keys();
  EXPECT_EQ(std::set<std::string>(keys.begin(), keys.end()), scalar);
  EXPECT_TRUE(scalar.count("material.particle_particle.friction"));
  EXPECT_FALSE(scalar.count("name"));
}

// A choice axis may also come by name: the same jobs as by position. Names on a numeric key, both
// kinds at once and an unknown name are refused with the names.
TEST(SweepExpansionAxes, AChoiceAxisMayComeByName) {
  hopper::v1::Axis named;
  named.set_key("hopper.thickness_boundary");
  named.add_names("walls");
  named.add_names("periodic");
  const wire::SweepExpansion out = expand(spec_of(minimal_keys(), {named}));
  ASSERT_THAT(out.errors, IsEmpty()) << text_of(out.errors);
  ASSERT_THAT(out.jobs, SizeIs(2));
  EXPECT_EQ(out.jobs[0].parameters, (Parameters{{"hopper.thickness_boundary", 1}}));
  EXPECT_EQ(out.jobs[0].resolved.hopper.thickness_boundary, dem::ThicknessBoundary::walls);
  EXPECT_EQ(out.jobs[1].scene_hash,
            expand(spec_of(minimal_keys(), {axis("hopper.thickness_boundary", {0})}))
                .jobs.at(0)
                .scene_hash);

  hopper::v1::Axis unknown = named;
  unknown.set_names(1, "wall");
  EXPECT_THAT(text_of(expand(spec_of(minimal_keys(), {unknown})).errors),
              HasSubstr("axes[0].names[1]: 'wall' is not a hopper.thickness_boundary; one of "
                        "periodic, walls"));
  hopper::v1::Axis both = named;
  both.add_values(0);
  EXPECT_THAT(text_of(expand(spec_of(minimal_keys(), {both})).errors),
              HasSubstr("values or names, not both"));
  hopper::v1::Axis numeric;
  numeric.set_key("hopper.thickness_m");
  numeric.add_names("thin");
  EXPECT_THAT(text_of(expand(spec_of(minimal_keys(), {numeric})).errors),
              HasSubstr("axes[0].names: 'hopper.thickness_m' is not a choice key"));
}

// The thickness boundary is an enumerated key: its axis carries the positions of its names, 0
// periodic and 1 walls, in dem::ThicknessBoundary's order (checked through the resolved scenes);
// any other number is refused with the names.
TEST(SweepExpansionAxes, ThicknessBoundaryIsAnAxisOfNamedValues) {
  const wire::SweepExpansion out =
      expand(spec_of(minimal_keys(), {axis("hopper.thickness_boundary", {0, 1})}));
  ASSERT_THAT(out.errors, IsEmpty()) << text_of(out.errors);
  ASSERT_THAT(out.jobs, SizeIs(2));
  EXPECT_EQ(out.jobs[0].resolved.hopper.thickness_boundary, dem::ThicknessBoundary::periodic);
  EXPECT_EQ(out.jobs[1].resolved.hopper.thickness_boundary, dem::ThicknessBoundary::walls);
  EXPECT_NE(out.jobs[0].scene_hash, out.jobs[1].scene_hash);
  EXPECT_THAT(wire::axis_value_names("hopper.thickness_boundary"),
              ElementsAre("periodic", "walls"));
  EXPECT_EQ(wire::axis_value_of_name("hopper.thickness_boundary", "walls"), 1.0);
  EXPECT_EQ(wire::axis_value_of_name("hopper.thickness_boundary", "wall"), std::nullopt);
  EXPECT_EQ(wire::axis_value_of_name("hopper.thickness_m", "walls"), std::nullopt);
  EXPECT_EQ(wire::axis_value_text("hopper.thickness_boundary", 1), "walls");
  EXPECT_EQ(wire::axis_value_text("hopper.thickness_m", 0.005), "0.005");
  EXPECT_THAT(wire::axis_value_names("hopper.thickness_m"), IsEmpty());

  for (const double bad : {2.0, 0.5, -1.0}) {
    const wire::SweepExpansion refused =
        expand(spec_of(minimal_keys(), {axis("hopper.thickness_boundary", {bad})}));
    EXPECT_THAT(refused.jobs, IsEmpty());
    ASSERT_THAT(refused.errors, SizeIs(1)) << bad;
    EXPECT_EQ(refused.errors[0].key, "axes[0].values[0]");
    EXPECT_THAT(
        refused.errors[0].message,
        HasSubstr("is not a valid hopper.thickness_boundary; one of 0 (periodic), 1 (walls)"));
  }
}

// The numerical settings of a speed-accuracy study are axes like any other, validated by the
// solver's schema: a time-step fraction above the Hertz cap is refused naming the job.
TEST(SweepExpansionAxes, NumericalSettingsAreAxesCheckedByTheSchema) {
  const wire::SweepExpansion ok = expand(spec_of(
      minimal_keys(),
      {axis("numerics.time_step_fraction", {0.1, 0.4}),
       axis("material.youngs_modulus_pa", {1e7, 6.3e10}), axis("particles.count", {50, 100})},
      hopper::v1::LIST));
  ASSERT_THAT(ok.errors, IsEmpty()) << text_of(ok.errors);
  ASSERT_THAT(ok.jobs, SizeIs(2));
  EXPECT_EQ(ok.jobs[1].resolved.numerics.time_step_fraction, 0.4);
  EXPECT_EQ(ok.jobs[1].resolved.material.youngs_modulus_pa, 6.3e10);
  EXPECT_EQ(ok.jobs[0].resolved.particles.count, 50);

  const wire::SweepExpansion refused =
      expand(spec_of(minimal_keys(), {axis("numerics.time_step_fraction", {0.2, 0.5})}));
  EXPECT_THAT(refused.jobs, IsEmpty());
  ASSERT_THAT(refused.errors, SizeIs(1));
  EXPECT_EQ(refused.errors[0].key, "numerics.time_step_fraction");
  EXPECT_THAT(refused.errors[0].message, HasSubstr("job (numerics.time_step_fraction = 0.5)"));
  EXPECT_THAT(refused.errors[0].message, HasSubstr("fraction at most 0.4"));
}

TEST(SweepExpansionAxes, KeyVariedTwiceIsRefused) {
  const wire::SweepExpansion out =
      expand(spec_of(minimal_keys(), {axis("hopper.outlet_width_m", {0.008}),
                                      axis("hopper.outlet_width_m", {0.01})}));
  EXPECT_THAT(out.jobs, IsEmpty());
  ASSERT_THAT(out.errors, SizeIs(1));
  EXPECT_EQ(out.errors[0].key, "axes[1].key");
  EXPECT_THAT(out.errors[0].message, HasSubstr("hopper.outlet_width_m"));
}

TEST(SweepExpansionAxes, AxisWithoutValuesIsRefused) {
  const wire::SweepExpansion out =
      expand(spec_of(minimal_keys(), {axis("hopper.outlet_width_m", {})}));
  EXPECT_THAT(out.jobs, IsEmpty());
  EXPECT_THAT(keys_of(out.errors), ElementsAre("axes[0].values"));
}

// ---------------------------------------------------------------------------------------------
// Limits of the server

TEST(SweepExpansionLimits, MoreThanMaxJobsIsRefusedAsOverLimit) {
  const hopper::v1::SweepSpec spec = spec_of(
      minimal_keys(),
      {axis("hopper.outlet_width_m", {0.008, 0.012}), axis("hopper.half_angle_deg", {30, 45, 60})});
  wire::SweepLimits limits;
  limits.max_jobs = 5;
  const wire::SweepExpansion out = expand(spec, limits);
  EXPECT_TRUE(out.over_limit);
  EXPECT_THAT(out.jobs, IsEmpty());
  ASSERT_THAT(out.errors, SizeIs(1));
  EXPECT_EQ(out.errors[0].key, "axes");
  EXPECT_THAT(out.errors[0].message, HasSubstr("6 jobs"));
  EXPECT_THAT(out.errors[0].message, HasSubstr("at most 5"));

  limits.max_jobs = 6;  // exactly at the limit is allowed
  const wire::SweepExpansion at_limit = expand(spec, limits);
  EXPECT_THAT(at_limit.errors, IsEmpty()) << text_of(at_limit.errors);
  EXPECT_FALSE(at_limit.over_limit);
  EXPECT_THAT(at_limit.jobs, SizeIs(6));
}

TEST(SweepExpansionLimits, MoreParticlesThanMaxParticlesIsRefusedAsOverLimit) {
  wire::SweepLimits limits;
  limits.max_particles = 50;  // the base has 100, a valid count for the schema
  const wire::SweepExpansion out =
      expand(spec_of(minimal_keys(), {axis("hopper.outlet_width_m", {0.008, 0.012})}), limits);
  EXPECT_TRUE(out.over_limit);
  EXPECT_THAT(out.jobs, IsEmpty());
  ASSERT_THAT(out.errors, SizeIs(1));  // the same problem in both jobs, reported once
  EXPECT_EQ(out.errors[0].key, "particles.count");
  EXPECT_THAT(out.errors[0].message, HasSubstr("at most 50"));

  limits.max_particles = 100;
  const wire::SweepExpansion at_limit = expand(spec_of(minimal_keys(), {}), limits);
  EXPECT_THAT(at_limit.errors, IsEmpty()) << text_of(at_limit.errors);
  EXPECT_FALSE(at_limit.over_limit);
}

// An invalid value is not a limit: the client must fix the sweep, not ask another server.
TEST(SweepExpansionLimits, InvalidValueIsNotOverLimit) {
  const wire::SweepExpansion out =
      expand(spec_of(minimal_keys(), {axis("hopper.outlet_width_m", {0.001})}));
  EXPECT_THAT(out.errors, SizeIs(1));
  EXPECT_FALSE(out.over_limit);
}

// ---------------------------------------------------------------------------------------------
// Alternative keys

// The base gives the surface tension; a Bond number axis replaces it rather than giving both
// (which the schema refuses).
TEST(SweepExpansionLiquid, BondAxisReplacesTheBaseSurfaceTension) {
  dem::RawScene base = wet_keys();
  base.erase("liquid.bond_number");
  base["liquid.surface_tension_n_m"] = "0.05";
  const dem::SceneParseResult parsed = dem::parse_scene(base);
  ASSERT_THAT(parsed.errors, IsEmpty()) << text_of(parsed.errors);

  const wire::SweepExpansion out = expand(spec_of(base, {axis("liquid.bond_number", {1, 2})}));
  ASSERT_THAT(out.errors, IsEmpty()) << text_of(out.errors);
  ASSERT_THAT(out.jobs, SizeIs(2));
  for (std::size_t i = 0; i < 2; ++i) {
    const wire::ExpandedJob& job = out.jobs[i];
    EXPECT_FALSE(job.scene.liquid().has_surface_tension_n_m());
    EXPECT_EQ(job.scene.liquid().bond_number(), i + 1.0);
    EXPECT_TRUE(job.resolved.liquid.wet);
    EXPECT_EQ(job.resolved.liquid.bond_number, i + 1.0);
  }
  EXPECT_NE(out.jobs[0].scene_hash, out.jobs[1].scene_hash);
}

// And the other way round: a surface tension axis replaces the base's Bond number.
TEST(SweepExpansionLiquid, SurfaceTensionAxisReplacesTheBaseBondNumber) {
  const wire::SweepExpansion out =
      expand(spec_of(wet_keys(), {axis("liquid.surface_tension_n_m", {0.01, 0.02})}));
  ASSERT_THAT(out.errors, IsEmpty()) << text_of(out.errors);
  ASSERT_THAT(out.jobs, SizeIs(2));
  EXPECT_FALSE(out.jobs[0].scene.liquid().has_bond_number());
  EXPECT_EQ(out.jobs[1].resolved.liquid.surface_tension_n_m, 0.02);
}

// Bo = 0 is the dry limit: every liquid key goes, so the job runs the dry kernel.
TEST(SweepExpansionLiquid, BondNumberZeroMakesTheJobDry) {
  const wire::SweepExpansion out =
      expand(spec_of(wet_keys(), {axis("liquid.bond_number", {0, 1})}));
  ASSERT_THAT(out.errors, IsEmpty()) << text_of(out.errors);
  ASSERT_THAT(out.jobs, SizeIs(2));
  EXPECT_FALSE(out.jobs[0].resolved.liquid.wet);
  EXPECT_FALSE(has_liquid_key(out.jobs[0].scene));
  EXPECT_EQ(out.jobs[0].parameters, (Parameters{{"liquid.bond_number", 0}}));
  // Equal to the dry base scene, so it shares its hash (and so its cached result).
  const dem::SceneParseResult dry = dem::parse_scene(minimal_keys());
  ASSERT_TRUE(dry.scene);
  EXPECT_EQ(out.jobs[0].scene_hash, wire::scene_hash(*dry.scene));
  EXPECT_TRUE(out.jobs[1].resolved.liquid.wet);
  EXPECT_EQ(out.jobs[1].resolved.liquid.bond_number, 1);
}

// A Bo = 0 job is dry whatever else varies: a liquid content axis must not bring back one liquid
// key (a wet scene without a surface tension or viscosity), whichever order the axes come in.
// The proto documents "a Bond number of 0 makes the job dry (every liquid key removed)".
TEST(SweepExpansionLiquid, BondNumberZeroIsDryWhateverTheAxisOrder) {
  const hopper::v1::Axis bond = axis("liquid.bond_number", {0, 1});
  const hopper::v1::Axis content = axis("liquid.content", {0.001, 0.002});
  for (const bool bond_first : {false, true}) {
    SCOPED_TRACE(bond_first ? "bond axis first" : "content axis first");
    const wire::SweepExpansion out = expand(
        spec_of(wet_keys(), bond_first ? std::vector{bond, content} : std::vector{content, bond}));
    EXPECT_THAT(out.errors, IsEmpty()) << text_of(out.errors);
    ASSERT_THAT(out.jobs, SizeIs(4));
    for (const wire::ExpandedJob& job : out.jobs) {
      double bo = -1;
      for (const auto& [key, value] : job.parameters) {
        if (key == "liquid.bond_number") bo = value;
      }
      EXPECT_EQ(job.resolved.liquid.wet, bo != 0) << "job " << job.index;
    }
  }
}

TEST(SweepExpansionLiquid, ContentAxisReplacesTheBaseVolumeRatio) {
  const wire::SweepExpansion out =
      expand(spec_of(wet_keys(), {axis("liquid.content", {0.001, 0.002})}));
  ASSERT_THAT(out.errors, IsEmpty()) << text_of(out.errors);
  ASSERT_THAT(out.jobs, SizeIs(2));
  for (const wire::ExpandedJob& job : out.jobs) {
    EXPECT_FALSE(job.scene.liquid().has_volume_ratio());
    EXPECT_TRUE(job.resolved.liquid.wet);
  }
  EXPECT_EQ(out.jobs[0].resolved.liquid.content, 0.001);
  EXPECT_EQ(out.jobs[1].resolved.liquid.content, 0.002);
}

// ---------------------------------------------------------------------------------------------
// Reporting

// An outlet narrower than a particle, on one axis value of a 2 x 2 grid: two jobs have it, but it
// is reported once, naming the first of them by its parameters; the sweep gives no jobs.
TEST(SweepExpansionErrors, InvalidAxisValueIsReportedOnceNamingTheJob) {
  const wire::SweepExpansion out =
      expand(spec_of(minimal_keys(), {axis("hopper.outlet_width_m", {0.01, 0.001}),
                                      axis("hopper.half_angle_deg", {30, 60})}));
  EXPECT_THAT(out.jobs, IsEmpty());
  EXPECT_FALSE(out.over_limit);
  ASSERT_THAT(out.errors, SizeIs(1));
  EXPECT_EQ(out.errors[0].key, "hopper.outlet_width_m");
  EXPECT_THAT(out.errors[0].message,
              StartsWith("job (hopper.outlet_width_m = 0.001, hopper.half_angle_deg = 30): "));
  EXPECT_THAT(out.errors[0].message, HasSubstr("not wider than the largest particle diameter"));
}

// A problem of the base is the same in every job: once, not once per job.
TEST(SweepExpansionErrors, BaseErrorIsReportedOnceNotPerJob) {
  dem::RawScene base = minimal_keys();
  base.erase("particles.density_kg_m3");
  const wire::SweepExpansion out =
      expand(spec_of(base, {axis("hopper.outlet_width_m", {0.008, 0.01, 0.012}),
                            axis("hopper.half_angle_deg", {30, 60})}));
  EXPECT_THAT(out.jobs, IsEmpty());
  ASSERT_THAT(out.errors, SizeIs(1));
  EXPECT_EQ(out.errors[0].key, "particles.density_kg_m3");
  EXPECT_THAT(out.errors[0].message,
              StartsWith("job (hopper.outlet_width_m = 0.008, hopper.half_angle_deg = 30): "
                         "missing"));
}

TEST(SweepExpansionErrors, ErrorOfASweepWithoutAxesNamesTheBaseScene) {
  dem::RawScene base = minimal_keys();
  base["hopper.half_angle_deg"] = "91";
  const wire::SweepExpansion out = expand(spec_of(base, {}));
  ASSERT_THAT(out.errors, SizeIs(1));
  EXPECT_EQ(out.errors[0].key, "hopper.half_angle_deg");
  EXPECT_THAT(out.errors[0].message, StartsWith("the base scene: "));
}

// Warnings (valid but outside a model's fitted range) do not stop the sweep.
TEST(SweepExpansionErrors, WarningsAreReportedOnceAndKeepTheJobs) {
  const wire::SweepExpansion out = expand(spec_of(
      wet_keys(), {axis("liquid.content", {0.06}), axis("hopper.half_angle_deg", {30, 60})}));
  ASSERT_THAT(out.errors, IsEmpty()) << text_of(out.errors);
  EXPECT_THAT(out.jobs, SizeIs(2));
  EXPECT_THAT(keys_of(out.warnings), ElementsAre("liquid.content"));
}

// ---------------------------------------------------------------------------------------------
// Scene hashes

TEST(SweepExpansionHash, IsSixtyFourLowerCaseHexCharacters) {
  const wire::SweepExpansion out = expand(spec_of(minimal_keys(), {}));
  ASSERT_THAT(out.jobs, SizeIs(1));
  const std::string& hash = out.jobs[0].scene_hash;
  ASSERT_EQ(hash.size(), 64u);
  for (char c : hash) EXPECT_TRUE(std::isdigit(c) || (c >= 'a' && c <= 'f')) << hash;
}

// The name is a label, not physics; a default given explicitly is the same scene.
TEST(SweepExpansionHash, EqualResolvedScenesHaveEqualHashes) {
  dem::RawScene named = minimal_keys();
  named["name"] = "first";
  dem::RawScene renamed = minimal_keys();
  renamed["name"] = "second";
  renamed["gravity_m_s2"] = "9.81";  // the default
  renamed["seed"] = "1";             // the default
  const wire::SweepExpansion a = expand(spec_of(named, {}));
  const wire::SweepExpansion b = expand(spec_of(renamed, {}));
  ASSERT_THAT(a.jobs, SizeIs(1));
  ASSERT_THAT(b.jobs, SizeIs(1));
  EXPECT_EQ(a.jobs[0].scene_hash, b.jobs[0].scene_hash);
  EXPECT_EQ(wire::scene_hash(a.jobs[0].resolved), wire::scene_hash(b.jobs[0].resolved));
}

TEST(SweepExpansionHash, DifferentValueGivesADifferentHash) {
  const wire::SweepExpansion out = expand(
      spec_of(minimal_keys(), {axis("hopper.outlet_width_m", {0.01, 0.010000000000000002})}));
  ASSERT_THAT(out.jobs, SizeIs(2));
  EXPECT_NE(out.jobs[0].scene_hash, out.jobs[1].scene_hash);

  dem::Scene scene = out.jobs[0].resolved;
  const std::string before = wire::scene_hash(scene);
  scene.particles.density_kg_m3 = 2501;
  EXPECT_NE(wire::scene_hash(scene), before);
}

// SHA-256 of the canonical text (the documented definition, service.proto Job.scene_hash), so
// that another program computing it independently finds the same cached results.
TEST(SweepExpansionHash, IsTheSha256OfTheCanonicalText) {
  const dem::Scene scene = *dem::parse_scene(minimal_keys()).scene;
  const std::string text = dem::canonical_scene_text(scene);
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  ASSERT_EQ(EVP_Digest(text.data(), text.size(), digest, &length, EVP_sha256(), nullptr), 1);
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) {
    static constexpr char kHex[] = "0123456789abcdef";
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 0xf];
  }
  EXPECT_EQ(wire::scene_hash(scene), hex);
}

// ---------------------------------------------------------------------------------------------
// Replicates by precision

hopper::v1::SweepSpec with_replicates(hopper::v1::SweepSpec spec, double target, int min_seeds,
                                      int max_seeds) {
  hopper::v1::Replicates* r = spec.mutable_replicates();
  r->set_until_relative_ci95(target);
  r->set_min_seeds(min_seeds);
  r->set_max_seeds(max_seeds);
  return spec;
}

// Every point once per seed 1..max, seeds slowest, the seed first among the parameters; the seeds
// beyond the minimum are held, and each job knows its point.
TEST(SweepExpansionReplicates, EveryPointRunsSeedsOneToMaxSeedsSlowest) {
  const wire::SweepExpansion out = expand(with_replicates(
      spec_of(minimal_keys(), {axis("hopper.outlet_width_m", {0.008, 0.012})}), 0.02, 2, 3));
  ASSERT_THAT(out.errors, IsEmpty()) << text_of(out.errors);
  ASSERT_THAT(out.jobs, SizeIs(6));
  const std::vector<Parameters> expected = {{{"seed", 1}, {"hopper.outlet_width_m", 0.008}},
                                            {{"seed", 1}, {"hopper.outlet_width_m", 0.012}},
                                            {{"seed", 2}, {"hopper.outlet_width_m", 0.008}},
                                            {{"seed", 2}, {"hopper.outlet_width_m", 0.012}},
                                            {{"seed", 3}, {"hopper.outlet_width_m", 0.008}},
                                            {{"seed", 3}, {"hopper.outlet_width_m", 0.012}}};
  for (std::size_t i = 0; i < out.jobs.size(); ++i) {
    const wire::ExpandedJob& job = out.jobs[i];
    EXPECT_EQ(job.parameters, expected[i]) << "job " << i;
    EXPECT_EQ(job.replicate_point, static_cast<int>(i % 2)) << "job " << i;
    EXPECT_EQ(job.held, i >= 4) << "job " << i;
    EXPECT_EQ(job.resolved.seed, static_cast<std::int64_t>(i / 2 + 1)) << "job " << i;
  }
  EXPECT_NE(out.jobs[0].scene_hash, out.jobs[2].scene_hash);
  const wire::SweepExpansion plain =
      expand(spec_of(minimal_keys(), {axis("hopper.outlet_width_m", {0.008})}));
  EXPECT_FALSE(plain.jobs.at(0).replicate_point);
}

TEST(SweepExpansionReplicates, ASeedAxisBesideThemIsRefused) {
  const wire::SweepExpansion out =
      expand(with_replicates(spec_of(minimal_keys(), {axis("seed", {1, 2})}), 0.02, 3, 10));
  EXPECT_THAT(keys_of(out.errors), ElementsAre("replicates"));
  EXPECT_THAT(text_of(out.errors), HasSubstr("cannot be combined with a seed axis"));
  EXPECT_THAT(out.jobs, IsEmpty());
}

TEST(SweepExpansionReplicates, TargetAndSeedCountsOutsideTheirRangesAreNamed) {
  const hopper::v1::SweepSpec base = spec_of(minimal_keys(), {});
  EXPECT_THAT(keys_of(expand(with_replicates(base, 0, 3, 10)).errors),
              ElementsAre("replicates.until_relative_ci95"));
  EXPECT_THAT(keys_of(expand(with_replicates(base, 1.5, 3, 10)).errors),
              ElementsAre("replicates.until_relative_ci95"));
  const auto one_seed = expand(with_replicates(base, 0.02, 1, 10));
  EXPECT_THAT(keys_of(one_seed.errors), ElementsAre("replicates.min_seeds"));
  EXPECT_THAT(text_of(one_seed.errors), HasSubstr("1 seeds; allowed 2 to 1000"));
  EXPECT_THAT(keys_of(expand(with_replicates(base, 0.02, 5, 4)).errors),
              ElementsAre("replicates.max_seeds"));
  EXPECT_THAT(keys_of(expand(with_replicates(base, 0.02, 5, 1001)).errors),
              ElementsAre("replicates.max_seeds"));
}

// The server's job limit counts every seed a point may run.
TEST(SweepExpansionReplicates, TheJobLimitCountsTheMaximumOfSeeds) {
  wire::SweepLimits limits;
  limits.max_jobs = 20;
  const wire::SweepExpansion out = expand(
      with_replicates(spec_of(minimal_keys(), {axis("hopper.outlet_width_m", {0.008, 0.012})}),
                      0.02, 3, 11),
      limits);
  EXPECT_TRUE(out.over_limit);
  EXPECT_THAT(text_of(out.errors), HasSubstr("22 jobs (2 points, up to 11 seeds each)"));
}

}  // namespace
