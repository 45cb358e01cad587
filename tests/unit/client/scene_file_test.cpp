// Scene files: YAML syntax and structure, "file:line: key: message" locations, the shipped
// reference scene (docs/physics.md, Reference scenes) and the generated key table of docs/scene.md.
#include "scene_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dem/scene.hpp"

namespace {

using ::testing::AllOf;
using ::testing::Contains;
using ::testing::DoubleEq;
using ::testing::DoubleNear;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::MatchesRegex;
using ::testing::Not;
using ::testing::SizeIs;
using ::testing::StartsWith;
using ::testing::UnorderedElementsAre;

// A valid scene; the line numbers are used by the tests below.
const std::string kBase =
    "name: test\n"                                               //  1
    "particles:\n"                                               //  2
    "  count: 100\n"                                             //  3
    "  diameter_m: 0.002\n"                                      //  4
    "  density_kg_m3: 2500\n"                                    //  5
    "material:\n"                                                //  6
    "  youngs_modulus_pa: 5e7\n"                                 //  7
    "  particle_particle: {restitution: 0.94, friction: 0.2}\n"  //  8
    "hopper:\n"                                                  //  9
    "  bin_width_m: 0.04\n"                                      // 10
    "  bin_height_m: 0.08\n"                                     // 11
    "  outlet_width_m: 0.01\n"                                   // 12
    "  half_angle_deg: 60\n"                                     // 13
    "  thickness_m: 0.005\n";                                    // 14

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string join(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& line : lines) text += line + "\n";
  return text;
}

// kBase with its 1-based line `number` replaced by `line`.
std::string replace_line(int number, const std::string& line) {
  std::vector<std::string> lines = lines_of(kBase);
  lines.at(static_cast<std::size_t>(number - 1)) = line;
  return join(lines);
}

// kBase with `line` inserted after its 1-based line `number`.
std::string insert_after(int number, const std::string& line) {
  std::vector<std::string> lines = lines_of(kBase);
  lines.insert(lines.begin() + number, line);
  return join(lines);
}

hopper::SceneFileResult read(const std::string& text) {
  return hopper::read_scene_text(text, "test.yaml");
}

std::vector<std::string> errors_of(const std::string& text) {
  hopper::SceneFileResult result = read(text);
  EXPECT_EQ(result.scene.has_value(), result.errors.empty()) << text;
  return result.errors;
}

std::string source_path(const std::string& relative) {
  return std::string(HOPPER_SOURCE_DIR) + "/" + relative;
}

TEST(SceneFile, BaseTextParses) {
  const hopper::SceneFileResult result = read(kBase);
  EXPECT_THAT(result.errors, IsEmpty());
  ASSERT_TRUE(result.scene.has_value());
  EXPECT_EQ(result.scene->name, "test");
  EXPECT_DOUBLE_EQ(result.scene->material.particle_particle.restitution, 0.94);
  EXPECT_DOUBLE_EQ(result.scene->material.particle_wall.restitution, 0.9);  // default
}

// docs/physics.md, Reference scenes: d = 2.24 mm, rho = 2500 kg/m^3, N = 6790, W = 125.44 mm (56
// d), W_o = 25.088 mm (11.2 d), theta = 90 deg, T = 5.6 mm (2.5 d) periodic, e_pp = 0.94, e_pw =
// 0.90, mu_pp = mu_pw = 0.2, no rolling friction.
TEST(SceneFile, AnandBaseSceneHasTheSpecValues) {
  const hopper::SceneFileResult result =
      hopper::read_scene_file(source_path("scenes/anand2008-base.yaml"));
  EXPECT_THAT(result.errors, IsEmpty());
  ASSERT_TRUE(result.scene.has_value());
  const dem::Scene& s = *result.scene;
  const double d = 2.24e-3;
  EXPECT_EQ(s.name, "anand2008-base");
  EXPECT_DOUBLE_EQ(s.particles.diameter_m, d);
  EXPECT_DOUBLE_EQ(s.particles.diameter_spread, 0);
  EXPECT_DOUBLE_EQ(s.particles.density_kg_m3, 2500);
  EXPECT_EQ(s.particles.count, 6790);
  EXPECT_THAT(s.hopper.bin_width_m, DoubleNear(0.12544, 1e-12));
  EXPECT_THAT(s.hopper.bin_width_m / d, DoubleNear(56, 1e-9));
  EXPECT_THAT(s.hopper.outlet_width_m, DoubleNear(0.025088, 1e-12));
  EXPECT_THAT(s.hopper.outlet_width_m / d, DoubleNear(11.2, 1e-9));
  EXPECT_DOUBLE_EQ(s.hopper.half_angle_deg, 90);
  EXPECT_THAT(s.hopper.thickness_m, DoubleNear(5.6e-3, 1e-12));
  EXPECT_THAT(s.hopper.thickness_m / d, DoubleNear(2.5, 1e-9));
  EXPECT_EQ(s.hopper.thickness_boundary, dem::ThicknessBoundary::periodic);
  EXPECT_DOUBLE_EQ(s.material.particle_particle.restitution, 0.94);
  EXPECT_DOUBLE_EQ(s.material.particle_wall.restitution, 0.90);
  EXPECT_DOUBLE_EQ(s.material.particle_particle.friction, 0.2);
  EXPECT_DOUBLE_EQ(s.material.particle_wall.friction, 0.2);
  EXPECT_DOUBLE_EQ(s.material.particle_particle.rolling_friction, 0);
  EXPECT_DOUBLE_EQ(s.material.particle_wall.rolling_friction, 0);
  EXPECT_LE(s.particles.count, dem::bin_capacity(s));
}

TEST(SceneFile, UnreadableFileReported) {
  const std::string path = source_path("scenes/no-such-scene.yaml");
  const hopper::SceneFileResult result = hopper::read_scene_file(path);
  EXPECT_FALSE(result.scene.has_value());
  EXPECT_THAT(result.errors, ElementsAre(AllOf(StartsWith(path), HasSubstr(": no such file"))));
  EXPECT_TRUE(result.unreadable);
}

TEST(SceneFile, BytesThatAreNotUtf8TextAreNamedWithTheirOffset) {
  EXPECT_THAT(hopper::read_scene_text(std::string("seed: 1\0", 8), "a.yaml").errors,
              ElementsAre("a.yaml: not a text file: byte 7 is 0; a scene file is YAML text"));
  EXPECT_THAT(
      hopper::read_scene_text("name: caf\xE9\n", "b.yaml").errors,
      ElementsAre("b.yaml: not UTF-8 text: byte 9 (0xE9) is not part of a UTF-8 character; a "
                  "scene file is YAML text"));
  // Well-formed UTF-8 is text: a name in Greek reads as a name.
  EXPECT_THAT(hopper::read_scene_keys("name: \xCE\xB8\n", "c.yaml").errors, IsEmpty());
}

TEST(SceneFile, ErrorsOfAFileStartWithItsPath) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "hopper_scene_file_test.yaml";
  {
    std::ofstream out(path);
    out << replace_line(13, "  half_angle_deg: 0");
  }
  const hopper::SceneFileResult result = hopper::read_scene_file(path);
  std::filesystem::remove(path);
  EXPECT_THAT(result.errors,
              ElementsAre(StartsWith(path.string() + ":13: hopper.half_angle_deg: 0 is outside")));
}

// ---------------------------------------------------------------------------------------------
// YAML syntax and structure

TEST(SceneFile, SyntaxErrorReportedWithLineNumber) {
  EXPECT_THAT(errors_of(replace_line(4, "  diameter_m: 0.002: 3")),
              ElementsAre(StartsWith("test.yaml:4: ")));
  EXPECT_THAT(errors_of(replace_line(4, "\tdiameter_m: 0.002")),
              ElementsAre(MatchesRegex("test\\.yaml:[0-9]+: .+")));
  // An unclosed flow sequence is noticed at the next line at the latest.
  const std::vector<std::string> unclosed = errors_of(replace_line(4, "  diameter_m: [0.002"));
  ASSERT_THAT(unclosed, SizeIs(1));
  EXPECT_THAT(unclosed[0], MatchesRegex("test\\.yaml:(4|5|6): .+"));
}

TEST(SceneFile, SequenceWhereScalarExpectedRefused) {
  EXPECT_THAT(errors_of(replace_line(3, "  count: [100, 200]")),
              Contains(StartsWith("test.yaml:3: particles.count: expected a single value or a "
                                  "mapping")));
  EXPECT_THAT(errors_of(replace_line(7, "  youngs_modulus_pa:\n    - 5e7\n    - 6e7")),
              Contains(StartsWith("test.yaml:7: material.youngs_modulus_pa: expected a single "
                                  "value or a mapping")));
  // An empty value is no value either.
  EXPECT_THAT(errors_of(replace_line(3, "  count:")),
              Contains(StartsWith("test.yaml:3: particles.count: expected a single value")));
}

// The key is in the file; saying it is missing as well points the user at the wrong problem.
TEST(SceneFile, SequenceValueNotAlsoReportedMissing) {
  EXPECT_THAT(errors_of(replace_line(3, "  count: [100, 200]")),
              ElementsAre(StartsWith("test.yaml:3: particles.count: expected a single value")));
}

TEST(SceneFile, KeyGivenTwiceRefused) {
  const hopper::SceneFileResult twice = read(insert_after(3, "  count: 200"));
  EXPECT_FALSE(twice.scene.has_value());
  EXPECT_THAT(twice.errors, ElementsAre(StartsWith("test.yaml:4: particles.count: given twice")));
  // Once nested and once dotted is the same key.
  EXPECT_THAT(errors_of(kBase + "particles.count: 300\n"),
              ElementsAre(StartsWith("test.yaml:15: particles.count: given twice")));
  // Inside a flow mapping.
  EXPECT_THAT(errors_of(replace_line(8,
                                     "  particle_particle: {restitution: 0.94, restitution: "
                                     "0.5}")),
              ElementsAre(StartsWith("test.yaml:8: material.particle_particle.restitution: given "
                                     "twice")));
}

TEST(SceneFile, FileThatIsNotAMappingRefused) {
  for (const std::string text :
       {"- 1\n- 2\n", "just some text\n", "42\n", "", "# only a comment\n"}) {
    SCOPED_TRACE(text);
    EXPECT_THAT(errors_of(text), ElementsAre(AllOf(StartsWith("test.yaml: "),
                                                   HasSubstr("a scene file is a YAML mapping"))));
  }
}

TEST(SceneFile, NonScalarKeyRefusedWithoutCrashing) {
  const hopper::SceneFileResult result = read("? [a, b]\n: 1\n" + kBase);
  EXPECT_FALSE(result.scene.has_value());
  EXPECT_THAT(result.errors, Not(IsEmpty()));
}

// ---------------------------------------------------------------------------------------------
// Line numbers of schema errors

TEST(SceneFile, LineNumberPointsAtTheOffendingKey) {
  EXPECT_THAT(
      errors_of(replace_line(13, "  half_angle_deg: 0")),
      ElementsAre(StartsWith("test.yaml:13: hopper.half_angle_deg: 0 is outside the allowed "
                             "range (0, 90] deg")));
  EXPECT_THAT(errors_of(replace_line(5, "  density_kg_m3: heavy")),
              ElementsAre(StartsWith("test.yaml:5: particles.density_kg_m3: 'heavy'")));
  EXPECT_THAT(errors_of(replace_line(1, "nme: test")),
              ElementsAre(StartsWith("test.yaml:1: nme: unknown key")));
  // Inside a flow mapping, the line of the mapping.
  EXPECT_THAT(errors_of(replace_line(8, "  particle_particle: {restitution: 1.5, friction: 0.2}")),
              ElementsAre(StartsWith("test.yaml:8: material.particle_particle.restitution: 1.5 is "
                                     "outside")));
  // Comments and blank lines count.
  EXPECT_THAT(errors_of("# a comment\n\n" + replace_line(13, "  half_angle_deg: 0")),
              ElementsAre(StartsWith("test.yaml:15: hopper.half_angle_deg: ")));
}

TEST(SceneFile, MissingKeyHasNoLineNumber) {
  EXPECT_THAT(
      errors_of(replace_line(11, "  bin_heigth_m: 0.08")),
      UnorderedElementsAre(StartsWith("test.yaml:11: hopper.bin_heigth_m: unknown key"),
                           StartsWith("test.yaml: hopper.bin_height_m: missing: required")));
}

TEST(SceneFile, CrossFieldErrorPointsAtTheNamedKey) {
  EXPECT_THAT(errors_of(replace_line(12, "  outlet_width_m: 0.002")),
              ElementsAre(StartsWith("test.yaml:12: hopper.outlet_width_m: 0.002 m is not wider")));
  EXPECT_THAT(
      errors_of(replace_line(3, "  count: 2000000")),
      ElementsAre(StartsWith("test.yaml:3: particles.count: 2000000 particles do not fit")));
  EXPECT_THAT(errors_of(replace_line(14, "  thickness_m: 0.001")),
              ElementsAre(StartsWith("test.yaml:14: hopper.thickness_m: 0.001 m is not above")));
}

TEST(SceneFile, SeveralProblemsInOneFileAllReported) {
  std::vector<std::string> lines = lines_of(kBase);
  lines[2] = "  count: 10.5";               // line 3
  lines[4] = "  density_kg_m3: -1";         // line 5
  lines[12] = "  half_angle_deg: 0";        // line 13
  lines.push_back("hopper.colour: green");  // line 15
  EXPECT_THAT(errors_of(join(lines)),
              UnorderedElementsAre(StartsWith("test.yaml:3: particles.count: 10.5"),
                                   StartsWith("test.yaml:5: particles.density_kg_m3: -1"),
                                   StartsWith("test.yaml:13: hopper.half_angle_deg: 0"),
                                   StartsWith("test.yaml:15: hopper.colour: unknown key")));
}

// ---------------------------------------------------------------------------------------------
// docs/scene.md

std::string trim_blank_lines(const std::string& text) {
  std::vector<std::string> lines = lines_of(text);
  auto blank = [](const std::string& line) {
    return line.find_first_not_of(" \t\r") == std::string::npos;
  };
  while (!lines.empty() && blank(lines.front())) lines.erase(lines.begin());
  while (!lines.empty() && blank(lines.back())) lines.pop_back();
  return join(lines);
}

TEST(SceneDocs, TableMatchesSchema) {
  const char* const regenerate =
      "docs/scene.md is out of date with the scene schema (dem/src/scene_schema.cpp): regenerate "
      "the "
      "table between <!-- scene-keys:begin --> and <!-- scene-keys:end --> with "
      "`build/release/client/hopper scene-keys`";
  std::ifstream in(source_path("docs/scene.md"));
  ASSERT_TRUE(in) << "docs/scene.md cannot be read; " << regenerate;
  std::string embedded;
  bool inside = false, begun = false, ended = false;
  for (std::string line; std::getline(in, line);) {
    if (line == "<!-- scene-keys:begin -->") {
      inside = begun = true;
    } else if (line == "<!-- scene-keys:end -->") {
      inside = false;
      ended = begun;
    } else if (inside) {
      embedded += line + "\n";
    }
  }
  ASSERT_TRUE(begun && ended) << "docs/scene.md lacks the lines <!-- scene-keys:begin --> and "
                                 "<!-- scene-keys:end -->; "
                              << regenerate;
  EXPECT_EQ(trim_blank_lines(embedded), dem::scene_schema_markdown()) << regenerate;
}

TEST(SceneDocs, SchemaTableListsEveryKeyOnce) {
  const std::string md = dem::scene_schema_markdown();
  const std::vector<dem::FieldDoc> docs = dem::scene_field_docs();
  EXPECT_THAT(lines_of(md), SizeIs(docs.size() + 2));  // header and separator
  for (const dem::FieldDoc& doc : docs) {
    SCOPED_TRACE(doc.key);
    EXPECT_NE(md.find("| `" + doc.key + "` |"), std::string::npos);
    EXPECT_EQ(doc.key.find('|'), std::string::npos);
    EXPECT_EQ(doc.description.find('|'), std::string::npos) << "a | would break the table";
  }
  EXPECT_THAT(md, HasSubstr("| `hopper.half_angle_deg` | deg | (0, 90] | required |"));
  EXPECT_THAT(md, HasSubstr("| `material.poisson_ratio` | 1 | [0, 0.5) | 0.3 |"));
}

// The fill-height study's scene (docs/speed-accuracy.md) is the base hopper in a bin 1.5 times
// taller, with room for 1.5 times the fill: nothing else differs.
TEST(SceneFile, TallBaseSceneIsTheBaseSceneInATallerBin) {
  const hopper::SceneFileResult base =
      hopper::read_scene_file(source_path("scenes/anand2008-base.yaml"));
  const hopper::SceneFileResult tall =
      hopper::read_scene_file(source_path("scenes/anand2008-base-tall.yaml"));
  ASSERT_TRUE(base.scene.has_value());
  ASSERT_TRUE(tall.scene.has_value());
  EXPECT_DOUBLE_EQ(tall.scene->hopper.bin_height_m, 1.5 * base.scene->hopper.bin_height_m);
  dem::Scene lowered = *tall.scene;
  lowered.hopper.bin_height_m = base.scene->hopper.bin_height_m;
  lowered.name = base.scene->name;
  EXPECT_EQ(dem::canonical_scene_text(lowered), dem::canonical_scene_text(*base.scene));
}

// Every scene the repository ships is valid and fits its bin.
TEST(SceneFile, EveryShippedSceneIsValid) {
  std::size_t scenes = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(HOPPER_SOURCE_DIR) + "/scenes")) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".yaml" || name.ends_with(".sweep.yaml")) continue;
    SCOPED_TRACE(entry.path().string());
    const hopper::SceneFileResult result = hopper::read_scene_file(entry.path());
    EXPECT_THAT(result.errors, IsEmpty());
    EXPECT_TRUE(result.scene.has_value());
    ++scenes;
  }
  EXPECT_GE(scenes, 8u);
}

}  // namespace

// A resolved scene written back (hopper export) reads as the same scene: the same canonical text,
// so the same hash and the same run, for every shipped scene, dry and wet, given by content or
// by Bond number.
TEST(ResolvedScene, EveryShippedSceneWrittenBackReadsAsTheSameScene) {
  int scenes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(source_path("scenes"))) {
    const std::string file = entry.path().filename().string();
    if (file.ends_with(".sweep.yaml")) continue;
    const hopper::SceneFileResult original = hopper::read_scene_file(entry.path());
    ASSERT_TRUE(original.scene) << file;
    const std::string text = *hopper::read_text_file(entry.path());
    const hopper::SceneKeys given = hopper::read_scene_keys(text, file);
    const std::string resolved = hopper::resolved_scene_yaml(*original.scene, given.keys);
    const hopper::SceneFileResult again = hopper::read_scene_text(resolved, file + " resolved");
    ASSERT_TRUE(again.scene) << file << ":\n" << resolved << ::testing::PrintToString(again.errors);
    EXPECT_EQ(dem::canonical_scene_text(*again.scene), dem::canonical_scene_text(*original.scene))
        << file;
    EXPECT_EQ(again.scene->name, original.scene->name);
    // Every key is written out, not only those the file gave.
    EXPECT_GT(hopper::read_scene_keys(resolved, file).keys.size(), given.keys.size()) << file;
    ++scenes;
  }
  EXPECT_GE(scenes, 10);
}

// Of two alternative keys, the one the scene gave is written and the derived one is not.
TEST(ResolvedScene, WritesTheAlternativeTheSceneGave) {
  const std::string wet =
      kBase + "liquid: {bond_number: 3.5, volume_ratio: 0.04, viscosity_pa_s: 0.001}\n";
  const hopper::SceneFileResult scene = hopper::read_scene_text(wet, "wet.yaml");
  ASSERT_TRUE(scene.scene) << ::testing::PrintToString(scene.errors);
  const std::string resolved =
      hopper::resolved_scene_yaml(*scene.scene, hopper::read_scene_keys(wet, "wet.yaml").keys);
  const dem::RawScene keys = hopper::read_scene_keys(resolved, "resolved").keys;
  EXPECT_TRUE(keys.contains("liquid.bond_number"));
  EXPECT_TRUE(keys.contains("liquid.volume_ratio"));
  EXPECT_FALSE(keys.contains("liquid.surface_tension_n_m"));
  EXPECT_FALSE(keys.contains("liquid.content"));
}
