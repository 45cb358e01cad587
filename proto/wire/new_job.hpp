// A job of an expanded sweep as the job store keeps it: the wire scene and its hashes, without the
// resolved scene the expansion validated (wire::ExpandedJob adds it), so that the store needs
// nothing of the solver.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hopper/v1/service.pb.h"

namespace wire {

struct NewJob {
  int index = 0;                                           // position in the expansion
  std::vector<std::pair<std::string, double>> parameters;  // axis key -> value, in axis order
  hopper::v1::Scene scene;                                 // the base with this job's values
  std::string scene_hash;
  std::string run_hash;  // wire::run_hash: shared by the scenes that differ only in their window
  hopper::v1::SceneValues values;  // what the fits and tables read of the scene (scene_values.hpp)
  // Replicates by precision (SweepSpec.replicates): the job's parameter point, from 0, and
  // whether its seed (its first parameter) lies beyond min_seeds, so that it waits to be needed.
  std::optional<int> replicate_point;
  bool held = false;
};

}  // namespace wire
