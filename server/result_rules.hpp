// What the job store asks of the solver's and the fits' rules, as an interface: the store keeps
// transitions, leases and events, and never links the solver or the fits. The service wires the
// implementation in (solver_result_rules.hpp); a job's stored scene and its source's run go in as
// the wire messages the store holds, and what comes back is stored as it is.
#pragma once

#include <optional>
#include <span>

#include "hopper/v1/service.pb.h"

namespace server {

// Whether a parameter point of a sweep with replicates by precision has run enough seeds.
struct ReplicatesReview {
  hopper::v1::ReplicatesOutcome outcome = hopper::v1::PENDING;  // PENDING, REACHED,
                                                                // MAX_REACHED or NO_RATE
  int more_runs = 0;                     // PENDING: how many seeds to add, >= 1
  std::optional<double> mean_rate_kg_s;  // from two rates on
  std::optional<double> relative_ci95;   // the 95% half-width over the mean, from two rates
};

class ResultRules {
 public:
  virtual ~ResultRules() = default;
  // The source's run read over the steady window of `scene` (another job's stored scene of the
  // same run): `source` with its rate read again from the run's discharge events; nothing when
  // the stored scene no longer parses.
  virtual std::optional<hopper::v1::RunSummary> read_over_window(
      const hopper::v1::Scene& scene, hopper::v1::RunSummary source,
      const hopper::v1::DischargeEvents& events) const = 0;
  // What the fits and the tables read of a stored scene, for the jobs stored before the server
  // kept it with each job; nothing when the scene no longer parses.
  virtual std::optional<hopper::v1::SceneValues> scene_values(
      const hopper::v1::Scene& scene) const = 0;
  // `rates_kg_s`: the rates of the point's seeds so far; `seeds_ended`: every seed that ended,
  // with or without a rate; `asked`: the sweep's replicates as submitted.
  virtual ReplicatesReview review_replicates(std::span<const double> rates_kg_s, int seeds_ended,
                                             const hopper::v1::Replicates& asked) const = 0;
};

}  // namespace server
