// A finished run as the wire reports it (RunSummary), with the discharge rate read from the run's
// discharge events over the scene's steady window (wire/steady_rate.hpp).
#pragma once

#include "dem/scene.hpp"
#include "dem/simulation.hpp"
#include "hopper/v1/service.pb.h"

namespace worker {

hopper::v1::RunSummary run_summary(const dem::Scene& scene, const dem::RunResult& result,
                                   const hopper::v1::DischargeEvents& events);

}  // namespace worker
