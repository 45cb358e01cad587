// Sweep files: the YAML front of SweepSpec, checked by the server's own expansion.
#include "sweep_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

class SweepFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("hopper-sweep-file-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    std::filesystem::copy_file(std::string(HOPPER_SOURCE_DIR) + "/scenes/small-flat.yaml",
                               dir_ / "base.yaml");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  hopper::SweepFileResult read(const std::string& yaml) {
    std::ofstream(dir_ / "s.sweep.yaml") << yaml;
    return hopper::read_sweep_file(dir_ / "s.sweep.yaml");
  }

  std::filesystem::path dir_;
};

TEST_F(SweepFile, GridAxesInFileOrderExpandToTheirProduct) {
  const auto result = read(
      "name: w\nscene: base.yaml\naxes:\n  hopper.outlet_width_m: [0.0112, 0.01344]\n"
      "  seed: [1, 2, 3]\n");
  ASSERT_THAT(result.errors, IsEmpty());
  EXPECT_EQ(result.jobs, 6u);
  ASSERT_EQ(result.spec->axes_size(), 2);
  EXPECT_EQ(result.spec->axes(0).key(), "hopper.outlet_width_m");
  EXPECT_EQ(result.spec->name(), "w");
  EXPECT_DOUBLE_EQ(result.spec->base().hopper().outlet_width_m(), 0.01344);  // from base.yaml
}

TEST_F(SweepFile, ListCombinationZipsTheAxes) {
  const auto result = read(
      "scene: base.yaml\ncombination: list\naxes:\n  hopper.outlet_width_m: [0.0112, 0.01344]\n"
      "  seed: [1, 2]\n");
  ASSERT_THAT(result.errors, IsEmpty());
  EXPECT_EQ(result.jobs, 2u);
}

// An enumerated key is written by its names; the spec carries their positions.
TEST_F(SweepFile, ThicknessBoundaryIsGivenByName) {
  const auto result =
      read("scene: base.yaml\naxes:\n  hopper.thickness_boundary: [walls, periodic]\n");
  ASSERT_THAT(result.errors, IsEmpty());
  EXPECT_EQ(result.jobs, 2u);
  EXPECT_THAT(result.spec->axes(0).values(), ElementsAre(1.0, 0.0));
  EXPECT_THAT(read("scene: base.yaml\naxes:\n  hopper.thickness_boundary: [walls, 1]\n").errors,
              ElementsAre(HasSubstr(
                  ":3: axes.hopper.thickness_boundary: '1' is not one of periodic, walls")));
}

TEST_F(SweepFile, ProblemsNameTheLineAndTheKey) {
  EXPECT_THAT(read("scene: base.yaml\ncolour: red\n").errors,
              ElementsAre(HasSubstr("s.sweep.yaml:2: colour: unknown key")));
  EXPECT_THAT(read("scene: base.yaml\ncombination: diagonal\n").errors,
              ElementsAre(HasSubstr(":2: combination: 'diagonal' is not grid or list")));
  EXPECT_THAT(read("scene: base.yaml\naxes:\n  seed: [1, two]\n").errors,
              ElementsAre(HasSubstr(":3: axes.seed: 'two' is not a number")));
  EXPECT_THAT(read("axes:\n  seed: [1]\n").errors, ElementsAre(HasSubstr("scene: missing")));
  // The path tried, at the line that names it.
  EXPECT_THAT(read("name: n\nscene: nowhere.yaml\n").errors,
              ElementsAre(HasSubstr("s.sweep.yaml:2: scene: " + (dir_ / "nowhere.yaml").string() +
                                    ": no such file")));
  // What the expansion finds is said at the axis's line, or at its section's.
  EXPECT_THAT(read("scene: base.yaml\naxes:\n  seed: [1]\n  material.particle_particle.frction: "
                   "[0.1]\n")
                  .errors,
              ElementsAre(HasSubstr("s.sweep.yaml:4: axes[1].key: "
                                    "'material.particle_particle.frction' cannot be varied")));
  EXPECT_THAT(read("scene: base.yaml\nseeds: {until_relative_ci: 0.02, min: 1}\n").errors,
              ElementsAre(HasSubstr("s.sweep.yaml:2: seeds.min:")));
}

// Found by the sweep-file fuzzer: a key that is a list or a mapping threw out of the reader and
// ended `hopper submit` with std::terminate.
TEST_F(SweepFile, AKeyThatIsNotAPlainNameIsAnError) {
  EXPECT_THAT(read("scene: base.yaml\n? [a, b]\n: 1\n").errors,
              ElementsAre(HasSubstr("s.sweep.yaml:2: a key must be a plain name")));
  EXPECT_THAT(read("scene: base.yaml\naxes:\n  ? {seed: 1}\n  : [1]\n").errors,
              ElementsAre(HasSubstr(":3: axes: a key must be a plain name")));
}

TEST_F(SweepFile, InvalidJobIsRefusedWithTheServersMessage) {
  const auto result = read("scene: base.yaml\naxes:\n  hopper.outlet_width_m: [0.001]\n");
  EXPECT_FALSE(result.spec.has_value());
  ASSERT_EQ(result.errors.size(), 1u);
  EXPECT_THAT(result.errors[0],
              HasSubstr("hopper.outlet_width_m: job (hopper.outlet_width_m = 0.001)"));
}

TEST(ShippedSweeps, EverySweepFileIsValid) {
  std::size_t sweeps = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(HOPPER_SOURCE_DIR) + "/scenes")) {
    if (!entry.path().filename().string().ends_with(".sweep.yaml")) continue;
    SCOPED_TRACE(entry.path().string());
    const auto result = hopper::read_sweep_file(entry.path());
    EXPECT_THAT(result.errors, IsEmpty());
    EXPECT_GT(result.jobs, 0u);
    ++sweeps;
  }
  EXPECT_GE(sweeps, 1u);
}

TEST_F(SweepFile, SeedsByPrecisionAreAMapping) {
  const auto result = read(
      "name: w\nscene: base.yaml\nseeds: {until_relative_ci: 0.02, max: 12}\naxes:\n"
      "  hopper.outlet_width_m: [0.0112, 0.01344]\n");
  ASSERT_THAT(result.errors, IsEmpty());
  ASSERT_TRUE(result.spec->has_replicates());
  EXPECT_EQ(result.spec->replicates().until_relative_ci95(), 0.02);
  EXPECT_EQ(result.spec->replicates().min_seeds(), 0);  // the server's default, 5
  EXPECT_EQ(wire::effective_replicates(result.spec->replicates()).min_seeds(), 5);
  EXPECT_EQ(result.spec->replicates().max_seeds(), 12);
  EXPECT_EQ(result.jobs, 24u);
}

TEST_F(SweepFile, SeedsByPrecisionProblemsAreNamedAsTheFileSpellsThem) {
  const auto with_axis =
      read("scene: base.yaml\nseeds: {until_relative_ci: 0.02}\naxes:\n  seed: [1, 2]\n");
  ASSERT_THAT(with_axis.errors, ElementsAre(HasSubstr("seeds: replicates by precision")));
  EXPECT_THAT(with_axis.errors[0], HasSubstr("cannot be combined with a seed axis"));
  EXPECT_THAT(read("scene: base.yaml\nseeds: {until_relative_ci: 0.02, min: 1}\n").errors,
              ElementsAre(HasSubstr("seeds.min: 1 seeds; allowed 2 to 1000")));
  EXPECT_THAT(read("scene: base.yaml\nseeds: {min: 3}\n").errors,
              ElementsAre(HasSubstr("seeds.until_relative_ci: missing")));
  EXPECT_THAT(read("scene: base.yaml\nseeds: {until_relative_ci: 0.02, mx: 3}\n").errors,
              ElementsAre(HasSubstr("seeds.mx: unknown key; did you mean 'max'?")));
  EXPECT_THAT(read("scene: base.yaml\nseeds: {until_relative_ci: two}\n").errors,
              ElementsAre(HasSubstr("seeds.until_relative_ci: 'two' is not a number")));
  EXPECT_THAT(read("scene: base.yaml\nseeds: [1, 2, 3]\n").errors,
              ElementsAre(HasSubstr("a list of seeds is an axis (axes.seed: [1, 2, 3])")));
}

}  // namespace
