#include "solver_result_rules.hpp"

#include "analysis/replicates.hpp"
#include "wire/scene_codec.hpp"
#include "wire/scene_values.hpp"
#include "wire/steady_rate.hpp"
#include "wire/sweep_expansion.hpp"

namespace server {

namespace v1 = hopper::v1;

std::optional<v1::RunSummary> SolverResultRules::read_over_window(
    const v1::Scene& scene, v1::RunSummary source, const v1::DischargeEvents& events) const {
  // Validated when it was submitted; parsing again fills in the window's defaults.
  const dem::SceneParseResult parsed = wire::parse_wire_scene(scene);
  if (!parsed.scene) return std::nullopt;
  wire::read_steady_rate(events, parsed.scene->discharge.steady_window_start,
                         parsed.scene->discharge.steady_window_end, source);
  return source;
}

std::optional<v1::SceneValues> SolverResultRules::scene_values(const v1::Scene& scene) const {
  const dem::SceneParseResult parsed = wire::parse_wire_scene(scene);
  if (!parsed.scene) return std::nullopt;
  return wire::scene_values(*parsed.scene);
}

ReplicatesReview SolverResultRules::review_replicates(std::span<const double> rates_kg_s,
                                                      int seeds_ended,
                                                      const v1::Replicates& asked) const {
  const v1::Replicates effective = wire::effective_replicates(asked);
  const analysis::ReplicateReview review = analysis::review_replicates(
      rates_kg_s, seeds_ended,
      {effective.until_relative_ci95(), effective.min_seeds(), effective.max_seeds()});
  ReplicatesReview out;
  switch (review.outcome) {
    case analysis::ReplicateOutcome::more:
      out.outcome = v1::PENDING;
      break;
    case analysis::ReplicateOutcome::reached:
      out.outcome = v1::REACHED;
      break;
    case analysis::ReplicateOutcome::max_reached:
      out.outcome = v1::MAX_REACHED;
      break;
    case analysis::ReplicateOutcome::no_rate:
      out.outcome = v1::NO_RATE;
      break;
  }
  out.more_runs = review.more_runs;
  out.mean_rate_kg_s = review.mean_kg_s;
  out.relative_ci95 = review.relative_half_width;
  return out;
}

}  // namespace server
