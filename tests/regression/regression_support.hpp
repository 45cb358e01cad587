// Shared pieces of the regression tests: the shipped scenes and the rate of a run.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "analysis/discharge_rate.hpp"
#include "dem/simulation.hpp"
#include "scene_file.hpp"

namespace regression {

// A scene of scenes/ by file name; fails the test if it does not parse.
inline dem::Scene shipped_scene(const std::string& name) {
  const auto file = hopper::read_scene_file(std::string(HOPPER_SOURCE_DIR) + "/scenes/" + name);
  EXPECT_TRUE(file.errors.empty()) << file.errors.front();
  return *file.scene;
}

// The run's discharge rate over the scene's steady window, kg/s (0, and a failure, if none).
inline double steady_rate_kg_s(const dem::Scene& scene, const dem::RunResult& result) {
  const auto rate = analysis::discharge_rate(result.exit_times_s, result.exit_masses_kg,
                                             scene.discharge.steady_window_start,
                                             scene.discharge.steady_window_end);
  EXPECT_TRUE(rate.has_value());
  return rate ? rate->rate_kg_s : 0;
}

// Two runs that must be one run to the bit (the same scene again, another vector path, a resumed
// checkpoint): every outcome, every exit and every sample compared exactly.
inline void expect_same_run_to_the_bit(const dem::RunResult& a, const dem::RunResult& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.end_reason, b.end_reason);
  EXPECT_EQ(a.fill_steps, b.fill_steps);
  EXPECT_EQ(a.discharge_steps, b.discharge_steps);
  EXPECT_EQ(a.neighbor_rebuilds, b.neighbor_rebuilds);
  EXPECT_EQ(a.settled, b.settled);
  EXPECT_EQ(a.bulk_density_kg_m3, b.bulk_density_kg_m3);
  EXPECT_EQ(a.settled_max_overlap_fraction, b.settled_max_overlap_fraction);
  EXPECT_EQ(a.max_overlap_fraction, b.max_overlap_fraction);
  EXPECT_EQ(a.bridges_at_gate_opening, b.bridges_at_gate_opening);
  EXPECT_EQ(a.max_bridges, b.max_bridges);
  EXPECT_EQ(a.discharged_mass_kg, b.discharged_mass_kg);
  EXPECT_EQ(a.exit_times_s, b.exit_times_s);
  EXPECT_EQ(a.exit_masses_kg, b.exit_masses_kg);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    EXPECT_EQ(a.samples[k].time_s, b.samples[k].time_s) << "sample " << k;
    EXPECT_EQ(a.samples[k].discharged_mass_kg, b.samples[k].discharged_mass_kg) << "sample " << k;
    EXPECT_EQ(a.samples[k].particles_left, b.samples[k].particles_left) << "sample " << k;
    EXPECT_EQ(a.samples[k].bridges, b.samples[k].bridges) << "sample " << k;
  }
}

}  // namespace regression
