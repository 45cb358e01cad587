// `hopper predict ID`: the rate the sweep's fitted correlation gives at a Bond number and outlet
// width, with a 95% prediction interval for one run, or the outlet width that gives a target rate
// (analysis/prediction.hpp; docs/cli.md).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "fit_command.hpp"
#include "service_commands.hpp"

namespace hopper {

struct PredictOptions {
  double bond_number = 0;
  std::optional<double> outlet_width_m;  // exactly one of these two
  std::optional<double> rate_kg_s;
  std::optional<double> half_angle_deg;
  std::optional<double> liquid_content;
  FitChoices fit;  // as `hopper fit`'s
  bool json = false;
};

// Exit 0 with a prediction, 3 when the sweep's fits give none for the point (stderr says why),
// 1 when the server cannot be asked.
int predict_command(const Connection& connection, std::int64_t sweep_id,
                    const PredictOptions& options);

}  // namespace hopper
