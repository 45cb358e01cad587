// The `hopper` command as a user runs it: a real process, its stdout, stderr and exit code.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "dem/version.hpp"

namespace {

using ::testing::HasSubstr;

struct Outcome {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class HopperCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("hopper-cli-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  Outcome run(const std::string& arguments) {
    const auto out = dir_ / "stdout", err = dir_ / "stderr";
    const std::string command = std::string(HOPPER_BINARY) + " " + arguments + " >" + out.string() +
                                " 2>" + err.string() + " </dev/null";
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
  }

  std::filesystem::path write_scene(const std::string& yaml) {
    const auto path = dir_ / "scene.yaml";
    std::ofstream(path) << yaml;
    return path;
  }

  std::filesystem::path dir_;
};

const char* kTinyScene = R"(name: tiny
particles: {count: 150, diameter_m: 2.24e-3, density_kg_m3: 2500}
material: {youngs_modulus_pa: 5.0e7}
hopper: {bin_width_m: 0.03, bin_height_m: 0.05, outlet_width_m: 0.012, half_angle_deg: 60, thickness_m: 5.6e-3}
discharge: {end_mass_fraction: 0.6}
output: {sample_interval_s: 0.01}
)";

// Every command the top-level help lists, so that a new command cannot be left without.
TEST_F(HopperCli, HelpOnEveryCommand) {
  const Outcome top = run("--help");
  ASSERT_EQ(top.exit_code, 0);
  std::istringstream lines(top.out.substr(top.out.find("Subcommands:")));
  std::vector<std::string> commands;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("  ", 0) == 0 && line.size() > 2 && line[2] != ' ') {
      commands.push_back(line.substr(2, line.find(' ', 2) - 2));
    }
  }
  EXPECT_THAT(commands, ::testing::IsSupersetOf({"run", "submit", "fit", "predict", "plot",
                                                 "tradeoff", "tradeoff-report", "demo"}));
  for (const std::string& command : commands) {
    const Outcome o = run(command + " --help");
    EXPECT_EQ(o.exit_code, 0) << command;
    EXPECT_THAT(o.out, HasSubstr("Usage")) << command;
  }
}

// All three programs say which version and source they were built from, the client's summaries
// too.
TEST_F(HopperCli, VersionNamesTheSourceRevisionOnEveryProgram) {
  for (const char* program : {HOPPER_BINARY, HOPPER_SERVER_BINARY, HOPPER_WORKER_BINARY}) {
    const std::string out = (dir_ / "version").string();
    const int status = std::system((std::string(program) + " --version >" + out).c_str());
    EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 0) << program;
    EXPECT_THAT(slurp(out), HasSubstr(std::string(dem::solver_version()) + " (source " +
                                      dem::source_revision() + ")"))
        << program;
  }
  const Outcome o = run("run --json --quiet " + write_scene(kTinyScene).string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const auto summary = nlohmann::json::parse(o.out);
  EXPECT_EQ(summary["solver_version"], dem::solver_version());
  EXPECT_EQ(summary["source_revision"], dem::source_revision());
  EXPECT_EQ(summary["scene_hash"].get<std::string>().size(), 64u);
}

TEST_F(HopperCli, JsonSummaryIsTheOnlyStdoutAndHasTheDocumentedFields) {
  const Outcome o = run("run --json --vtk " + (dir_ / "frames").string() + " --out " +
                        (dir_ / "out").string() + " " + write_scene(kTinyScene).string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const auto summary = nlohmann::json::parse(o.out);  // throws if anything else is on stdout
  for (const char* key :
       {"status", "particles", "dt_s", "steps", "wall_s", "particle_steps_per_s",
        "bulk_density_kg_m3", "discharge_rate_kg_s", "discharge_rate_standard_error_kg_s"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  EXPECT_EQ(summary["status"], "RUN_STATUS_COMPLETED");  // the enum value's name
  EXPECT_EQ(summary["particles"], "150");  // int64: a string in protobuf's JSON mapping
  EXPECT_GT(summary["discharge_rate_kg_s"].get<double>(), 0);

  // The files agree with the summary: the CSV ends at the discharged mass, frames exist.
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "out" / "summary.json")), summary);
  const std::string csv = slurp(dir_ / "out" / "discharge.csv");
  EXPECT_THAT(csv, HasSubstr("time_s,discharged_mass_kg,particles_left,bridges\n"));
  // The frames are ParaView series (tests/paraview reads them back with VTK's readers).
  std::size_t frames = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir_ / "frames")) {
    if (entry.path().extension() != ".vtp") continue;
    EXPECT_THAT(slurp(entry.path()), HasSubstr("<VTKFile type=\"PolyData\""));
    ++frames;
  }
  EXPECT_GT(frames, 2u);
  for (const char* series : {"fill.pvd", "discharge.pvd"}) {
    EXPECT_THAT(slurp(dir_ / "frames" / series), HasSubstr("<VTKFile type=\"Collection\""));
  }
}

// A first progress line comes before the solver's first sample, and says where the run ends.
TEST_F(HopperCli, ProgressStartsBeforeTheFirstSampleAndNamesTheEnd) {
  const Outcome o = run("run " + write_scene(kTinyScene).string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_THAT(o.err,
              ::testing::StartsWith("tiny: 150 particles, 1 thread; filling (a sample every"))
      << o.err;
  EXPECT_THAT(o.err, HasSubstr("ends at 60% discharged)"));
}

TEST_F(HopperCli, InvalidSceneExitsTwoNamingEveryProblem) {
  const Outcome o =
      run("run " + write_scene(R"(particles: {count: 150, diameter_m: 2.24e-3, density_kg_m3: 2500}
material: {youngs_modulus_pa: 5.0e7, colour: red}
hopper: {bin_width_m: 0.03, bin_height_m: 0.05, outlet_width_m: 0.001, half_angle_deg: 95, thickness_m: 5.6e-3}
)")
                       .string());
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_THAT(o.err, HasSubstr("material.colour: unknown key"));
  EXPECT_THAT(o.err,
              HasSubstr("hopper.half_angle_deg: 95 is outside the allowed range (0, 90] deg"));
  EXPECT_TRUE(o.out.empty());
}

TEST_F(HopperCli, DivergedRunExitsThree) {
  std::string scene = kTinyScene;
  scene += "numerics: {max_overlap_fraction: 1.0e-4}\n";
  const Outcome o = run("run --quiet " + write_scene(scene).string());
  EXPECT_EQ(o.exit_code, 3);
  EXPECT_THAT(o.out, HasSubstr("diverged"));
  EXPECT_THAT(o.err, HasSubstr("exceeds numerics.max_overlap_fraction"));
}

// As README.md and docs/cli.md say: a scene that cannot be read is an I/O error (1), with the
// path and the reason; it was CLI11's usage error (64) before.
TEST_F(HopperCli, MissingOrUnreadableSceneExitsOneSayingWhy) {
  const Outcome missing = run("run " + (dir_ / "nope.yaml").string());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.err, HasSubstr((dir_ / "nope.yaml").string() + ": no such file"));
  const Outcome folder = run("run " + dir_.string());
  EXPECT_EQ(folder.exit_code, 1);
  EXPECT_THAT(folder.err, HasSubstr(dir_.string() + ": a folder, not a file"));
}

// A binary file is named as such, not quoted byte by byte by the YAML parser.
TEST_F(HopperCli, ABinarySceneIsSaidToBeNotText) {
  const Outcome o = run("run " + write_scene(std::string("seed: 1\n\x7f"
                                                         "ELF\0\1",
                                                         14))
                                     .string());
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_THAT(o.err, HasSubstr(": not a text file: byte 12 is 0; a scene file is YAML text"));
}

TEST_F(HopperCli, UnknownFlagIsAUsageError) {
  const Outcome o = run("run --bogus " + write_scene(kTinyScene).string());
  EXPECT_EQ(o.exit_code, 64);
  EXPECT_THAT(o.err, HasSubstr("--bogus"));
}

}  // namespace
