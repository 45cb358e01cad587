// The contact law's vector paths: the same loop compiled for the x86-64 baseline and for AVX2 must
// give the same run to the bit, since workers on different processors share one result cache and
// resume each other's work. Whole runs of the small shipped scenes, dry and wet, compared field by
// field.
#include <gtest/gtest.h>

#include "regression_support.hpp"

namespace regression {
namespace {

void expect_same_run(const dem::RunResult& a, const dem::RunResult& b) {
  EXPECT_EQ(a.fill_steps, b.fill_steps);
  EXPECT_EQ(a.discharge_steps, b.discharge_steps);
  EXPECT_EQ(a.neighbor_rebuilds, b.neighbor_rebuilds);
  EXPECT_EQ(a.exit_times_s, b.exit_times_s);
  EXPECT_EQ(a.exit_masses_kg, b.exit_masses_kg);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    EXPECT_EQ(a.samples[k].discharged_mass_kg, b.samples[k].discharged_mass_kg) << "sample " << k;
  }
  EXPECT_EQ(a.max_overlap_fraction, b.max_overlap_fraction);
}

TEST(KernelPaths, BaselineAndAvx2GiveTheSameRunToTheBit) {
  if (!__builtin_cpu_supports("avx2")) {
    GTEST_SKIP() << "this processor has no AVX2: only the baseline path exists here";
  }
  for (const char* name : {"small-flat.yaml", "small-wet.yaml"}) {
    SCOPED_TRACE(name);
    dem::Scene scene = shipped_scene(name);
    scene.discharge.end_mass_fraction = 0.15;
    const dem::RunResult baseline =
        dem::Simulation(scene, {.vector_width = dem::VectorWidth::baseline}).run();
    const dem::RunResult wide =
        dem::Simulation(scene, {.vector_width = dem::VectorWidth::best}).run();
    ASSERT_GT(baseline.discharged_particles, 0);
    expect_same_run(baseline, wide);
  }
}

}  // namespace
}  // namespace regression
