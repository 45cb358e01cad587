// A finished run as the wire reports it (RunSummary), with the discharge rate fitted by analysis/.
#pragma once

#include "dem/scene.hpp"
#include "dem/simulation.hpp"
#include "hopper/v1/service.pb.h"

namespace worker {

hopper::v1::RunSummary run_summary(const dem::Scene& scene, const dem::RunResult& result);

}  // namespace worker
