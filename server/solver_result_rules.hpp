// The job store's result rules (result_rules.hpp) from the solver's scene schema, the steady-rate
// reader and the replicate rule of the fits (analysis/replicates.hpp).
#pragma once

#include "result_rules.hpp"

namespace server {

class SolverResultRules final : public ResultRules {
 public:
  std::optional<hopper::v1::RunSummary> read_over_window(
      const hopper::v1::Scene& scene, hopper::v1::RunSummary source,
      const hopper::v1::DischargeEvents& events) const override;
  std::optional<hopper::v1::SceneValues> scene_values(
      const hopper::v1::Scene& scene) const override;
  ReplicatesReview review_replicates(std::span<const double> rates_kg_s, int seeds_ended,
                                     const hopper::v1::Replicates& asked) const override;
};

}  // namespace server
