// The summary of one run as the stable JSON document of docs/cli.md,
// and the M(t) CSV. docs/cli.md ("The JSON summary") documents every field.
#pragma once

#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include "dem/scene.hpp"
#include "dem/simulation.hpp"

namespace hopper {

nlohmann::ordered_json run_summary_json(const dem::Scene& scene, const dem::RunResult& result);
// M(t) as CSV (time_s, discharged_mass_kg, particles_left, bridges), numbers in their shortest
// exact form: `hopper run --out` and `hopper export` write the same file for the same run.
std::string mass_csv(std::span<const dem::MassSample> samples);

}  // namespace hopper
