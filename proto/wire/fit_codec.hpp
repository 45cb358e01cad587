// The fits on the wire: a sweep's results become the runs analysis::fit_sweep takes, and its
// SweepFit becomes hopper.v1.SweepFit. The server's GetFit and the client's `hopper predict` read
// runs the same way through sweep_runs, each run's scene from its job's SceneValues (no scene is
// parsed again).
#pragma once

#include <string>
#include <vector>

#include "analysis/sweep_fit.hpp"
#include "hopper/v1/fit.pb.h"
#include "hopper/v1/service.pb.h"

namespace wire {

struct SweepRuns {
  std::vector<analysis::SweepRun> runs;  // the succeeded runs that report a discharge rate
  std::string error;  // set, and runs empty, when a result's job carries no scene values
};

SweepRuns sweep_runs(const hopper::v1::GetResultsResponse& results);

hopper::v1::SweepFit to_proto(const analysis::SweepFit& fit);

}  // namespace wire
