// The summary of one run as the stable JSON document of docs/cli.md. docs/cli.md ("The JSON
// summary") documents every field.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "dem/scene.hpp"
#include "dem/simulation.hpp"

namespace hopper {

nlohmann::ordered_json run_summary_json(const dem::Scene& scene, const dem::RunResult& result);

}  // namespace hopper
