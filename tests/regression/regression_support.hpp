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

}  // namespace regression
