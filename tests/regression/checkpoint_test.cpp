// Checkpoints (Simulation::restore): a run stopped at a checkpoint and continued from it in a
// fresh simulation ends with the uninterrupted run's result to the bit, in the fill and in the
// discharge, dry and wet, on one thread and on two; a checkpoint that cannot be continued is
// refused with its reason and leaves the simulation able to run from the start.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <optional>

#include "checkpoint_header.hpp"
#include "regression_support.hpp"

namespace regression {
namespace {

// Takes one checkpoint at the first stop of the loop where `when` holds, then stops the run there,
// as a worker killed right after its checkpoint would.
struct CheckpointThenStop final : dem::RunObserver {
  std::function<bool(const dem::Progress&)> when;
  dem::Progress latest;
  bool seen_progress = false;
  std::optional<dem::Checkpoint> taken;

  void on_progress(const dem::Progress& p) override {
    latest = p;
    seen_progress = true;
  }
  bool checkpoint_requested() override { return !taken && seen_progress && when(latest); }
  void on_checkpoint(dem::Checkpoint c) override { taken = std::move(c); }
  bool stop_requested() override { return taken.has_value(); }
};

dem::Scene short_scene(const char* name) {
  dem::Scene scene = shipped_scene(name);
  scene.discharge.end_mass_fraction = 0.3;
  return scene;
}

// Runs the scene whole, and again stopped at a checkpoint and resumed from it.
void expect_resume_to_the_bit(const dem::Scene& scene, int threads,
                              std::function<bool(const dem::Progress&)> when) {
  const dem::RunResult whole = dem::Simulation(scene, {.threads = threads}).run();
  ASSERT_EQ(whole.status, dem::RunStatus::completed) << whole.message;
  ASSERT_GT(whole.discharged_particles, 50);

  CheckpointThenStop stopper;
  stopper.when = std::move(when);
  const dem::RunResult stopped = dem::Simulation(scene, {.threads = threads}).run(&stopper);
  ASSERT_TRUE(stopper.taken.has_value());
  ASSERT_EQ(stopped.status, dem::RunStatus::cancelled);

  dem::Simulation resumed_simulation(scene, {.threads = threads});
  const auto refusal = resumed_simulation.restore(stopper.taken->bytes);
  ASSERT_FALSE(refusal.has_value()) << *refusal;
  expect_same_run_to_the_bit(resumed_simulation.run(), whole);
}

bool mid_discharge(const dem::Progress& p) {
  return p.phase == dem::Phase::discharge && p.discharged_mass_kg > 0.1 * p.filled_mass_kg;
}

TEST(Checkpoint, DryRunResumedMidDischargeEndsToTheBit) {
  expect_resume_to_the_bit(short_scene("small-flat.yaml"), 1, mid_discharge);
}

TEST(Checkpoint, DryRunResumedDuringTheFillEndsToTheBit) {
  expect_resume_to_the_bit(short_scene("small-flat.yaml"), 1, [](const dem::Progress& p) {
    return p.phase == dem::Phase::fill && p.time_s > 0.05;
  });
}

// Bridges, their squeeze films and the wall bridges are history too.
TEST(Checkpoint, WetRunResumedMidDischargeEndsToTheBit) {
  expect_resume_to_the_bit(short_scene("small-wet.yaml"), 1, mid_discharge);
}

TEST(Checkpoint, TwoThreadRunResumedMidDischargeEndsToTheBit) {
  expect_resume_to_the_bit(short_scene("small-flat.yaml"), 2, mid_discharge);
}

// Walton-Braun keeps each contact's largest overlap.
TEST(Checkpoint, HystereticRunResumedMidDischargeEndsToTheBit) {
  expect_resume_to_the_bit(short_scene("small-walton-braun.yaml"), 1, mid_discharge);
}

class CheckpointRefusal : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new dem::Scene(short_scene("small-flat.yaml"));
    CheckpointThenStop stopper;
    stopper.when = [](const dem::Progress& p) { return p.time_s > 0.02; };
    dem::Simulation(*scene_, {}).run(&stopper);
    bytes_ = new std::string(stopper.taken->bytes);
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete bytes_;
  }
  // The refusal of `bytes` by a fresh simulation of the scene (with `threads`), which must still
  // run from the start afterwards.
  static std::string refusal_of(const std::string& bytes, int threads = 1) {
    dem::Simulation simulation(*scene_, {.threads = threads});
    const auto refusal = simulation.restore(bytes);
    EXPECT_TRUE(refusal.has_value());
    return refusal.value_or("");
  }
  static dem::Scene* scene_;
  static std::string* bytes_;
};
dem::Scene* CheckpointRefusal::scene_ = nullptr;
std::string* CheckpointRefusal::bytes_ = nullptr;

TEST_F(CheckpointRefusal, AFlippedBitAnywhereInTheStateIsCorrupt) {
  for (std::size_t at : {bytes_->size() / 2, bytes_->size() - 1, std::size_t{60}}) {
    std::string damaged = *bytes_;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x10);
    EXPECT_NE(refusal_of(damaged).find("corrupt"), std::string::npos) << "byte " << at;
  }
}

// A state whose checksum holds but whose contact flag is 2: the kernel reads a pair whose byte
// exceeds its contact's as one that has just separated, so only 0 and 1 are accepted. The flags
// are found as the state lays them out: the pairs' contact bytes, then their bridge bytes, each
// vector after its 64-bit length.
TEST_F(CheckpointRefusal, AContactFlagOtherThanZeroOrOneIsCorrupt) {
  const std::size_t header = dem::checkpoint_header(*scene_, 1, "").size();
  std::string state = bytes_->substr(header);
  const auto length_at = [&](std::size_t at) {
    std::uint64_t length = 0;
    std::memcpy(&length, state.data() + at, sizeof length);
    return length;
  };
  const auto all_flags = [&](std::size_t from, std::uint64_t count) {
    return std::all_of(state.begin() + from, state.begin() + from + count,
                       [](char c) { return c == 0 || c == 1; });
  };
  std::optional<std::size_t> flags;
  for (std::size_t at = 0; !flags && at + 16 <= state.size(); ++at) {
    const std::uint64_t pairs = length_at(at);
    if (pairs < 100 || pairs > (state.size() - at - 16) / 2) continue;  // both vectors fit
    if (length_at(at + 8 + pairs) == pairs && all_flags(at + 8, pairs) &&
        all_flags(at + 16 + pairs, pairs)) {
      flags = at + 8;
    }
  }
  ASSERT_TRUE(flags) << "no contact and bridge flags found in the state";
  state[*flags] = 2;
  const std::string refusal = refusal_of(dem::checkpoint_header(*scene_, 1, state) + state);
  EXPECT_NE(refusal.find("neither 0 nor 1"), std::string::npos) << refusal;
}

TEST_F(CheckpointRefusal, ATruncatedCheckpointIsCorrupt) {
  EXPECT_NE(refusal_of(bytes_->substr(0, bytes_->size() - 8)).find("corrupt"), std::string::npos);
  EXPECT_NE(refusal_of(bytes_->substr(0, 20)).find("corrupt"), std::string::npos);
}

TEST_F(CheckpointRefusal, BytesThatAreNoCheckpointAreSaidToBeSo) {
  EXPECT_EQ(refusal_of("not a checkpoint at all"), "not a hopper checkpoint");
  EXPECT_NE(refusal_of("").find("corrupt"), std::string::npos);
}

// The header: magic (8 bytes), format (4), byte order (4), then the solver version's length (8)
// and its characters.
TEST_F(CheckpointRefusal, AnotherSolverVersionIsRefusedNamingBoth) {
  std::string other = *bytes_;
  other[24] = other[24] == '9' ? '8' : '9';
  const std::string refusal = refusal_of(other);
  EXPECT_NE(refusal.find("written by solver"), std::string::npos) << refusal;
  EXPECT_NE(refusal.find(dem::solver_version()), std::string::npos) << refusal;
}

TEST_F(CheckpointRefusal, AnotherSceneIsRefused) {
  dem::Scene other = *scene_;
  other.hopper.outlet_width_m *= 1.1;
  dem::Simulation simulation(other, {});
  EXPECT_EQ(simulation.restore(*bytes_).value_or(""), "the checkpoint belongs to another scene");
}

TEST_F(CheckpointRefusal, AnotherThreadCountIsRefused) {
  EXPECT_NE(refusal_of(*bytes_, 2).find("1 threads, this run has 2"), std::string::npos);
}

// A refused checkpoint leaves the simulation as it was: its run is the uninterrupted one.
TEST_F(CheckpointRefusal, ARefusedCheckpointLeavesTheRunToStartFromTheBeginning) {
  std::string damaged = *bytes_;
  damaged.back() = static_cast<char>(damaged.back() ^ 1);
  dem::Simulation simulation(*scene_, {});
  ASSERT_TRUE(simulation.restore(damaged).has_value());
  const dem::RunResult after_refusal = simulation.run();
  const dem::RunResult fresh = dem::Simulation(*scene_, {}).run();
  EXPECT_EQ(after_refusal.exit_times_s, fresh.exit_times_s);
  EXPECT_EQ(after_refusal.fill_steps, fresh.fill_steps);
}

}  // namespace
}  // namespace regression
