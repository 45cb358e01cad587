// `hopper fit ID`: the Beverloo fits, C(Bo) and the critical angle of a sweep's results, as the
// server's GetFit computes them (analysis::fit_sweep; docs/cli.md).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "analysis/sweep_fit.hpp"
#include "service_commands.hpp"

namespace hopper {

// The choices a fit depends on: hopper fit and hopper plot send them to the server's GetFit, and
// hopper predict, which needs the fits' covariances, takes the same flags and fits with fit_runs.
struct FitChoices {
  std::string form = "best";     // best (by AIC), linear, exponential or power_law
  double angle_threshold = 0.1;  // fraction above the high-angle plateau that marks theta_c
  bool include_jammed = false;   // fit the jammed runs too
};

struct FitOptions {
  bool json = false;
  FitChoices choices;
};

// Exit 3 when the sweep has no series that any fit applies to.
inline constexpr int kExitNothingToFit = 3;

// A sweep's results, and its succeeded runs with the scene quantities the fits need.
struct SweepResults {
  hopper::v1::GetResultsResponse response;
  std::vector<analysis::SweepRun> runs;
};
// Prints why on stderr and returns nothing if the results cannot be fetched or read.
std::optional<SweepResults> fetch_sweep_results(const Connection& connection, std::int64_t sweep_id,
                                                const char* command);

// The fit GetFit computes from the same runs for the same choices (the form is one of the four
// names, as the command line checks).
analysis::SweepFit fit_runs(std::span<const analysis::SweepRun> runs, const FitChoices& choices);

// The server's fit of the sweep for these choices (GetFit); prints why on stderr, naming
// `command`, and returns nothing when it cannot be fetched.
std::optional<hopper::v1::SweepFit> fetch_fit(const Connection& connection, std::int64_t sweep_id,
                                              const FitChoices& choices, const char* command);

int fit_command(const Connection& connection, std::int64_t sweep_id, const FitOptions& options);

}  // namespace hopper
