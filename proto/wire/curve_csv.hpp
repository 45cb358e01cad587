// M(t) as CSV (time_s, discharged_mass_kg, particles_left, bridges), numbers in their shortest
// exact form: `hopper run --out`, `hopper export` and the dashboard write the same file for the
// same run.
#pragma once

#include <span>
#include <string>

#include "dem/simulation.hpp"
#include "hopper/v1/service.pb.h"

namespace wire {

std::string mass_csv(std::span<const dem::MassSample> samples);
// The summary's curve, as mass_csv writes the samples it was made from.
std::string curve_csv(const hopper::v1::RunSummary& summary);

}  // namespace wire
