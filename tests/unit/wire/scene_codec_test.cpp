// The converter between the wire's Scene message and the solver's scene keys
// (proto/wire/scene_codec.hpp): the proto and the schema name the same keys, numbers survive the
// trip exactly, bad keys and bad text are reported with their key, and validation is the solver's.
#include "wire/scene_codec.hpp"

#include <gmock/gmock.h>
#include <google/protobuf/descriptor.h>
#include <gtest/gtest.h>

#include <charconv>
#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "dem/scene.hpp"
#include "hopper/v1/scene.pb.h"
#include "minimal_scene.hpp"

namespace {

using google::protobuf::FieldDescriptor;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::SizeIs;
using ::testing::StartsWith;

// Only the keys without a default, plus the Young's modulus Hertz-Mindlin needs.
dem::RawScene minimal_keys() {
  return hopper_test::minimal_scene_keys();
}

// "key: message" lines, to show in a failure (gtest would print a FieldError as raw bytes).
std::string text_of(const std::vector<dem::FieldError>& errors) {
  std::string text;
  for (const dem::FieldError& error : errors) text += error.key + ": " + error.message + "\n";
  return text;
}

std::vector<std::string> keys_of(const std::vector<dem::FieldError>& errors) {
  std::vector<std::string> keys;
  for (const dem::FieldError& error : errors) keys.push_back(error.key);
  return keys;
}

std::set<std::string> key_set(const dem::RawScene& keys) {
  std::set<std::string> out;
  for (const auto& [key, text] : keys) out.insert(key);
  return out;
}

// The scalar field a dotted key names in the Scene message, found the way the codec walks it.
const FieldDescriptor* wire_field(const std::string& key) {
  const google::protobuf::Descriptor* message = hopper::v1::Scene::descriptor();
  std::string::size_type start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? dot : dot - start);
    const FieldDescriptor* field = message->FindFieldByName(part);
    if (field == nullptr) return nullptr;
    if (dot == std::string::npos) return field;
    if (field->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE) return nullptr;
    message = field->message_type();
    start = dot + 1;
  }
}

std::optional<double> read_double(const std::string& text) {
  double value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

hopper::v1::Scene scene_of(const dem::RawScene& keys) {
  hopper::v1::Scene scene;
  const std::vector<dem::FieldError> errors = wire::scene_from_keys(keys, scene);
  EXPECT_THAT(errors, IsEmpty()) << text_of(errors);
  return scene;
}

// ---------------------------------------------------------------------------------------------
// Schema parity

// The proto and the solver's schema must name exactly the same keys: a field added to one and not
// the other would be silently dropped (or refused as unknown) between client and solver.
TEST(WireSceneSchema, WireKeysAreExactlyTheSchemaKeys) {
  std::set<std::string> schema;
  for (const dem::FieldDoc& doc : dem::scene_field_docs()) schema.insert(doc.key);
  const std::vector<std::string> wire_keys = wire::scene_wire_keys();
  const std::set<std::string> wire(wire_keys.begin(), wire_keys.end());
  EXPECT_EQ(wire.size(), wire_keys.size()) << "a key appears twice in the proto";
  EXPECT_EQ(wire, schema);
}

// The codec handles doubles, int64 and strings only; every key must map to one of those, and
// every field must have explicit presence, or an unset field could not fall back to the default.
TEST(WireSceneSchema, EveryWireKeyIsAnOptionalScalarOfASupportedType) {
  for (const std::string& key : wire::scene_wire_keys()) {
    SCOPED_TRACE(key);
    const FieldDescriptor* field = wire_field(key);
    ASSERT_NE(field, nullptr);
    EXPECT_TRUE(field->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE ||
                field->cpp_type() == FieldDescriptor::CPPTYPE_INT64 ||
                field->cpp_type() == FieldDescriptor::CPPTYPE_STRING);
    EXPECT_TRUE(field->has_presence());
    EXPECT_FALSE(field->is_repeated());
  }
}

// ---------------------------------------------------------------------------------------------
// Round trips

// Every wire key set to a value that is easy to lose in a text round trip (values with no short
// decimal form, extremes of the double range, 2^53): each must come back as text that reads as the
// identical double (or the identical whole number or string).
TEST(WireSceneRoundTrip, EveryFieldSurvivesKeysToSceneToKeys) {
  const std::vector<std::string> doubles = {"0.1",
                                            "1e-7",
                                            "2500",
                                            "0.30000000000000004",
                                            "5e7",
                                            "1.7976931348623157e308",
                                            "2.2250738585072014e-308",
                                            "0.3333333333333333",
                                            "-3.5",
                                            "123456789.12345679",
                                            "0"};
  const std::vector<std::string> integers = {"9007199254740992", "100", "0", "-7"};
  const std::vector<std::string> strings = {"a name with spaces", "hertz_mindlin", "walls", ""};
  dem::RawScene keys;
  std::size_t d = 0, i = 0, s = 0;
  for (const std::string& key : wire::scene_wire_keys()) {
    const FieldDescriptor* field = wire_field(key);
    ASSERT_NE(field, nullptr) << key;
    switch (field->cpp_type()) {
      case FieldDescriptor::CPPTYPE_DOUBLE:
        keys[key] = doubles[d++ % doubles.size()];
        break;
      case FieldDescriptor::CPPTYPE_INT64:
        keys[key] = integers[i++ % integers.size()];
        break;
      default:
        keys[key] = strings[s++ % strings.size()];
        break;
    }
  }

  const hopper::v1::Scene scene = scene_of(keys);
  const dem::RawScene back = wire::scene_to_keys(scene);

  EXPECT_EQ(key_set(back), key_set(keys));
  for (const auto& [key, text] : keys) {
    SCOPED_TRACE(key + " = " + text);
    ASSERT_TRUE(back.count(key));
    const FieldDescriptor* field = wire_field(key);
    if (field->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE) {
      const std::optional<double> original = read_double(text);
      const std::optional<double> returned = read_double(back.at(key));
      ASSERT_TRUE(original && returned) << back.at(key);
      EXPECT_EQ(*returned, *original) << back.at(key);  // identical, not merely near
    } else {
      EXPECT_EQ(back.at(key), text);
    }
  }
}

// A valid wet scene that gives every optional key (one of each alternative pair) resolves to the
// same scene after the trip through the wire.
TEST(WireSceneRoundTrip, ResolvedSceneIsUnchangedByTheWire) {
  dem::RawScene keys = minimal_keys();
  for (const auto& [key, text] : dem::RawScene{
           {"name", "round trip"},
           {"seed", "9007199254740992"},
           {"gravity_m_s2", "9.80665"},
           {"particles.diameter_spread", "0.1"},
           {"particles.density_kg_m3", "2500.0000000000005"},
           {"material.poisson_ratio", "0.30000000000000004"},
           {"material.particle_particle.restitution", "0.94"},
           {"material.particle_particle.friction", "0.2"},
           {"material.particle_particle.rolling_friction", "1e-7"},
           {"material.particle_wall.restitution", "0.9"},
           {"material.particle_wall.friction", "0.1"},
           {"material.particle_wall.rolling_friction", "0.001"},
           {"hopper.thickness_boundary", "walls"},
           {"fill.settle_kinetic_energy_ratio", "1e-4"},
           {"fill.max_settle_time_s", "2"},
           {"discharge.removal_depth_m", "0.004"},
           {"discharge.end_mass_fraction", "0.9"},
           {"discharge.max_time_s", "30"},
           {"discharge.jam_time_s", "1"},
           {"discharge.steady_window_start", "0.2"},
           {"discharge.steady_window_end", "0.8"},
           {"numerics.time_step_fraction", "0.1"},
           {"numerics.neighbor_skin_m", "0.0004"},
           {"numerics.health_check_interval_steps", "200"},
           {"numerics.max_overlap_fraction", "0.05"},
           {"liquid.bond_number", "1"},
           {"liquid.contact_angle_deg", "10"},
           {"liquid.volume_ratio", "0.01"},
           {"liquid.viscosity_pa_s", "0"},
           {"liquid.min_gap_m", "2e-5"},
           {"output.sample_interval_s", "0.01"},
           {"output.vtk_interval_s", "0"},
       }) {
    keys[key] = text;
  }
  const dem::SceneParseResult direct = dem::parse_scene(keys);
  ASSERT_THAT(direct.errors, IsEmpty()) << text_of(direct.errors);

  const dem::RawScene back = wire::scene_to_keys(scene_of(keys));
  EXPECT_EQ(key_set(back), key_set(keys));
  const dem::SceneParseResult wired = dem::parse_scene(back);
  ASSERT_THAT(wired.errors, IsEmpty()) << text_of(wired.errors);
  EXPECT_EQ(dem::canonical_scene_text(*wired.scene), dem::canonical_scene_text(*direct.scene));
  EXPECT_EQ(wired.scene->name, "round trip");  // not in the canonical text, but still carried
}

// The reverse trip: a message set in code becomes keys that read back into an equal message.
TEST(WireSceneRoundTrip, SceneToKeysToSceneGivesAnEqualMessage) {
  hopper::v1::Scene scene;
  scene.set_seed(42);
  scene.mutable_particles()->set_count(100);
  scene.mutable_particles()->set_diameter_m(0.1 + 0.2);
  scene.mutable_hopper()->set_outlet_width_m(1e-7);
  scene.mutable_hopper()->set_thickness_boundary("periodic");
  scene.mutable_liquid()->set_bond_number(2500);

  hopper::v1::Scene back;
  const std::vector<dem::FieldError> errors =
      wire::scene_from_keys(wire::scene_to_keys(scene), back);
  EXPECT_THAT(errors, IsEmpty()) << text_of(errors);
  EXPECT_EQ(back.SerializeAsString(), scene.SerializeAsString());
}

// ---------------------------------------------------------------------------------------------
// Unset fields

// Only the fields set in the message become keys, so the schema's defaults apply to the rest.
TEST(WireSceneUnset, UnsetOptionalFieldsAreAbsentFromTheKeys) {
  hopper::v1::Scene scene;
  scene.mutable_particles()->set_count(100);
  scene.mutable_hopper()->set_outlet_width_m(0.01);
  EXPECT_EQ(wire::scene_to_keys(scene),
            (dem::RawScene{{"particles.count", "100"}, {"hopper.outlet_width_m", "0.01"}}));
}

// Presence, not the value, decides: a field set to 0 (proto3's default value) is still a key.
TEST(WireSceneUnset, FieldSetToZeroIsPresent) {
  hopper::v1::Scene scene;
  scene.set_seed(0);
  scene.mutable_particles()->set_diameter_spread(0);
  scene.mutable_material()->set_contact_model("");
  EXPECT_EQ(wire::scene_to_keys(scene), (dem::RawScene{{"seed", "0"},
                                                       {"particles.diameter_spread", "0"},
                                                       {"material.contact_model", ""}}));
}

// An empty Liquid message gives no keys: the scene stays dry (any liquid key would make it wet).
TEST(WireSceneUnset, EmptySubMessageGivesNoKeysAndTheDefaultsApply) {
  hopper::v1::Scene scene = scene_of(minimal_keys());
  scene.mutable_liquid();
  scene.mutable_fill();
  EXPECT_EQ(key_set(wire::scene_to_keys(scene)), key_set(minimal_keys()));

  const dem::SceneParseResult parsed = wire::parse_wire_scene(scene);
  ASSERT_THAT(parsed.errors, IsEmpty()) << text_of(parsed.errors);
  EXPECT_FALSE(parsed.scene->liquid.wet);
  EXPECT_EQ(parsed.scene->seed, 1);
  EXPECT_EQ(parsed.scene->gravity_m_s2, 9.81);
  EXPECT_EQ(parsed.scene->fill.max_settle_time_s, 2);
}

// ---------------------------------------------------------------------------------------------
// Errors of scene_from_keys

TEST(WireSceneFromKeys, UnknownKeyIsReportedAndTheOthersAreSet) {
  dem::RawScene keys = minimal_keys();
  keys["hopper.outlet_width"] = "0.01";  // misspelt: no such field
  hopper::v1::Scene scene;
  const std::vector<dem::FieldError> errors = wire::scene_from_keys(keys, scene);
  ASSERT_THAT(errors, SizeIs(1));
  EXPECT_EQ(errors[0].key, "hopper.outlet_width");
  EXPECT_EQ(errors[0].message, "unknown key; did you mean 'hopper.outlet_width_m'?");
  EXPECT_EQ(scene.hopper().outlet_width_m(), 0.01);
  EXPECT_EQ(scene.particles().count(), 100);
}

// "hopper" names a section (a message), not a value; "hopper.bin_width_m.x" reaches below a
// scalar. Neither may be taken for a field.
TEST(WireSceneFromKeys, KeysNamingASectionOrBelowAScalarAreUnknown) {
  hopper::v1::Scene scene;
  const std::vector<dem::FieldError> errors = wire::scene_from_keys(
      {{"hopper", "1"}, {"hopper.bin_width_m.x", "1"}, {"nosuch.key", "1"}, {"", "1"}}, scene);
  EXPECT_THAT(keys_of(errors), ElementsAre("", "hopper", "hopper.bin_width_m.x", "nosuch.key"));
  for (const dem::FieldError& error : errors) EXPECT_THAT(error.message, StartsWith("unknown key"));
  EXPECT_EQ(errors[2].message, "unknown key; did you mean 'hopper.bin_width_m'?");
  EXPECT_THAT(wire::scene_to_keys(scene), IsEmpty());
}

TEST(WireSceneFromKeys, NonNumericTextForADoubleIsReportedWithTheKey) {
  for (const std::string text : {"abc", "0.01m", "", "nan", "inf", " 0.01"}) {
    SCOPED_TRACE("'" + text + "'");
    hopper::v1::Scene scene;
    const std::vector<dem::FieldError> errors =
        wire::scene_from_keys({{"hopper.outlet_width_m", text}}, scene);
    ASSERT_THAT(errors, SizeIs(1));
    EXPECT_EQ(errors[0].key, "hopper.outlet_width_m");
    EXPECT_THAT(errors[0].message, HasSubstr("'" + text + "'"));
    EXPECT_FALSE(scene.hopper().has_outlet_width_m());
  }
}

TEST(WireSceneFromKeys, FractionForAnInt64FieldIsReportedWithTheKey) {
  hopper::v1::Scene scene;
  const std::vector<dem::FieldError> errors =
      wire::scene_from_keys({{"particles.count", "1.5"}}, scene);
  ASSERT_THAT(errors, SizeIs(1));
  EXPECT_EQ(errors[0].key, "particles.count");
  EXPECT_THAT(errors[0].message, HasSubstr("1.5"));
  EXPECT_THAT(errors[0].message, HasSubstr("whole number"));
  EXPECT_FALSE(scene.particles().has_count());
}

// Whole numbers may be written in exponent form, as the solver's own schema accepts them.
TEST(WireSceneFromKeys, ExponentFormIsAcceptedForAWholeInt64) {
  hopper::v1::Scene scene;
  EXPECT_THAT(wire::scene_from_keys({{"particles.count", "1e3"}}, scene), IsEmpty());
  EXPECT_EQ(scene.particles().count(), 1000);
  EXPECT_THAT(wire::scene_from_keys({{"seed", "9007199254740993"}}, scene), IsEmpty());
  EXPECT_EQ(scene.seed(), 9007199254740993);  // read exactly, not through a double
}

// ---------------------------------------------------------------------------------------------
// Validation is the solver's

// The server validates a wire scene with the same schema as the client validates a file: the
// same value gives the same key and the same message.
TEST(WireSceneValidation, OutOfRangeValueGivesTheSameErrorAsTheSchema) {
  dem::RawScene keys = minimal_keys();
  keys["particles.diameter_spread"] = "0.7";  // [0, 0.5]
  const dem::SceneParseResult direct = dem::parse_scene(keys);
  ASSERT_THAT(keys_of(direct.errors), ElementsAre("particles.diameter_spread"));

  const dem::SceneParseResult wired = wire::parse_wire_scene(scene_of(keys));
  EXPECT_FALSE(wired.scene.has_value());
  ASSERT_THAT(keys_of(wired.errors), ElementsAre("particles.diameter_spread"));
  EXPECT_EQ(wired.errors[0].message, direct.errors[0].message);
}

TEST(WireSceneValidation, OutOfRangeIntegerGivesTheSameErrorAsTheSchema) {
  dem::RawScene keys = minimal_keys();
  keys["particles.count"] = "0";  // [1, 2e6]
  const dem::SceneParseResult direct = dem::parse_scene(keys);
  const dem::SceneParseResult wired = wire::parse_wire_scene(scene_of(keys));
  ASSERT_THAT(keys_of(direct.errors), ElementsAre("particles.count"));
  ASSERT_THAT(keys_of(wired.errors), ElementsAre("particles.count"));
  EXPECT_EQ(wired.errors[0].message, direct.errors[0].message);
}

TEST(WireSceneValidation, MissingRequiredFieldIsReported) {
  dem::RawScene keys = minimal_keys();
  keys.erase("hopper.outlet_width_m");
  const dem::SceneParseResult wired = wire::parse_wire_scene(scene_of(keys));
  EXPECT_THAT(keys_of(wired.errors), ElementsAre("hopper.outlet_width_m"));
}

TEST(WireSceneValidation, ValidSceneParses) {
  const dem::SceneParseResult wired = wire::parse_wire_scene(scene_of(minimal_keys()));
  ASSERT_THAT(wired.errors, IsEmpty()) << text_of(wired.errors);
  EXPECT_EQ(wired.scene->particles.count, 100);
  EXPECT_EQ(wired.scene->hopper.outlet_width_m, 0.01);
}

}  // namespace
