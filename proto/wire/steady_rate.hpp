// The discharge rate of a run summary is a reading of the run's discharge events over the scene's
// steady window (docs/physics.md, Correlations). The worker reads its own run with it, and the
// server reads a stored run for a scene that differs from the run's only in its window
// (docs/service.md).
#pragma once

#include "dem/simulation.hpp"
#include "hopper/v1/service.pb.h"

namespace wire {

hopper::v1::DischargeEvents discharge_events(const dem::RunResult& result);

// Sets the summary's discharge_rate_kg_s, its standard error, the window's first and last exit
// time and its exits from the events over the window [window_start, window_end] (fractions of the
// discharged mass), or clears them where the window holds too few events for a line
// (analysis::discharge_rate).
void read_steady_rate(const hopper::v1::DischargeEvents& events, double window_start,
                      double window_end, hopper::v1::RunSummary& summary);

}  // namespace wire
