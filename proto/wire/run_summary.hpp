// The one summary of a finished run (hopper.v1.RunSummary), built where the run ran: the worker
// reports it, `hopper run` prints it (--json) and writes it (--out). The discharge rate is read
// from the run's discharge events over the scene's steady window (wire/steady_rate.hpp).
#pragma once

#include "dem/scene.hpp"
#include "dem/simulation.hpp"
#include "hopper/v1/service.pb.h"

namespace wire {

hopper::v1::RunSummary run_summary(const dem::Scene& scene, const dem::RunResult& result,
                                   const hopper::v1::DischargeEvents& events);

}  // namespace wire
