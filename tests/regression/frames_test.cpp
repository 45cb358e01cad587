// Frames (dem/vtk.hpp) show the run as it is: at every frame of a wet hopper the snapshot's
// bridges are the system's live bridges, and asking for frames leaves the run's result as it was.
#include <gtest/gtest.h>

#include "regression_support.hpp"

namespace regression {
namespace {

struct FrameChecker final : dem::RunObserver {
  int frames = 0;
  void on_frame(const dem::ParticleView& view) override {
    ++frames;
    const dem::ContactSnapshot snapshot = view.system.contact_snapshot();
    EXPECT_EQ(static_cast<std::int64_t>(snapshot.bridges.size()), view.system.bridge_count())
        << dem::to_string(view.phase) << " t=" << view.time_s;
    EXPECT_EQ(snapshot.contacts.size(), view.system.size());
  }
};

TEST(Frames, ShowEveryLiveBridgeAndLeaveTheResultAsItWas) {
  dem::Scene scene = shipped_scene("small-wet.yaml");
  scene.discharge.end_mass_fraction = 0.3;
  const dem::RunResult without = dem::Simulation(scene).run();
  scene.output.vtk_interval_s = 0.02;
  FrameChecker checker;
  const dem::RunResult with = dem::Simulation(scene).run(&checker);
  EXPECT_GT(checker.frames, 10);
  expect_same_run_to_the_bit(with, without);
}

}  // namespace
}  // namespace regression
