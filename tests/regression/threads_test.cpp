// Threads that share one scene's steps (SolverOptions::threads): a run is deterministic for a given
// thread count, and another count changes only the order of the force sums, so its rate is the
// same within the replicate scatter.
#include <gtest/gtest.h>

#include <cmath>

#include "regression_support.hpp"

namespace regression {
namespace {

dem::Scene short_small_flat() {
  dem::Scene scene = shipped_scene("small-flat.yaml");
  scene.discharge.end_mass_fraction = 0.4;
  return scene;
}

TEST(Threads, TwoThreadsGiveTheSameRunToTheBitEachTime) {
  const dem::Scene scene = short_small_flat();
  const dem::RunResult first = dem::Simulation(scene, {.threads = 2}).run();
  const dem::RunResult second = dem::Simulation(scene, {.threads = 2}).run();
  ASSERT_GT(first.discharged_particles, 0);
  expect_same_run_to_the_bit(first, second);
}

// small-flat's rate scatters by 3.4% from seed to seed (bench/README.md, six seeds); a change of
// summation order moves a run as much as a change of seed, so two runs differ with a standard
// deviation of about 3.4% x sqrt(2) = 4.8%, and 15% is three of them. A chunk's lost or doubled
// forces would not stay inside it: the bed would neither settle to the same density nor flow at
// the same rate. The runs are deterministic, so the check does not flake from run to run.
TEST(Threads, TwoThreadsDischargeAtTheRateOfOne) {
  const dem::Scene scene = short_small_flat();
  const dem::RunResult one = dem::Simulation(scene, {.threads = 1}).run();
  const dem::RunResult two = dem::Simulation(scene, {.threads = 2}).run();
  ASSERT_EQ(two.status, dem::RunStatus::completed) << two.message;
  const double rate_one = steady_rate_kg_s(scene, one), rate_two = steady_rate_kg_s(scene, two);
  EXPECT_NEAR(rate_two / rate_one, 1, 0.15) << rate_one << " against " << rate_two << " kg/s";
  // The settled density scatters by 1.4% (21 of 1544 kg/m^3), a difference by 2%: 5% is 2.5 of
  // them.
  EXPECT_NEAR(two.bulk_density_kg_m3 / one.bulk_density_kg_m3, 1, 0.05);
  EXPECT_NE(one.exit_times_s, two.exit_times_s) << "two threads should sum in another order";
  // The summaries say which count gave which bits.
  EXPECT_EQ(one.threads, 1);
  EXPECT_EQ(two.threads, 2);
}

}  // namespace
}  // namespace regression
