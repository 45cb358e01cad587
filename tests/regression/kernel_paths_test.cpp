// The contact law's vector paths: the same loop compiled for the x86-64 baseline and for AVX2 must
// give the same run to the bit, since workers on different processors share one result cache and
// resume each other's work. Whole runs of the small shipped scenes, dry and wet, compared field by
// field.
#include <gtest/gtest.h>

#include "regression_support.hpp"

namespace regression {
namespace {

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
    expect_same_run_to_the_bit(baseline, wide);
  }
}

}  // namespace
}  // namespace regression
