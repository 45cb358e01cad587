// Replicates by precision: when has a parameter point run enough seeds? The rule of a sweep that
// asks for seeds until the 95% interval of a point's mean discharge rate W (kg/s) is narrow
// enough (docs/sweeps.md, "Replicates by precision").
//
// With n rates of mean W̄ and sample standard deviation s, the interval's half-width relative to
// the mean is
//   h = t(0.975, n - 1) s / (sqrt(n) |W̄|).
// A point is done when at least min_runs seeds have ended and h <= target (the fixed-width
// sequential rule of Chow and Robbins 1965, Ann. Math. Stat. 36:457, with the t quantile in place
// of the normal one), or when max_runs have ended. Otherwise it asks for
//   n_needed = ceil((t(0.975, n - 1) s / (target |W̄|))^2)
// rates in all (Stein's 1945 two-stage estimate, Ann. Math. Stat. 16:243), at least one more run
// and at most as many as have ended, so that one noisy estimate of s can no more than double the
// point's seeds before it is judged again.
//
// A run ended without a rate (jammed, failed, dead) counts as a seed spent, not as a rate. A point
// whose first min_runs seeds all ended without one is done too (no_rate): it jams or fails, and a
// flowing seed now and then would give the rate of a flow that the point seldom has, not the
// point's; a user who wants it anyway raises min_runs.
#pragma once

#include <optional>
#include <span>

namespace analysis {

struct ReplicateTarget {
  double relative_half_width = 0.02;  // of the 95% interval, as a fraction of the mean; (0, 1]
  int min_runs = 3;                   // >= 2
  int max_runs = 24;                  // >= min_runs
};

enum class ReplicateOutcome { more, reached, max_reached, no_rate };

struct ReplicateReview {
  ReplicateOutcome outcome = ReplicateOutcome::more;
  int more_runs = 0;  // outcome more: how many seeds to add, >= 1
  // Set from two rates on.
  std::optional<double> mean_kg_s;
  std::optional<double> relative_half_width;
};

// `rates_kg_s`: the rates of the point's runs so far; `runs_ended`: every seed that ended, with or
// without a rate (>= rates_kg_s.size()). The target is trusted (validated at the boundary).
ReplicateReview review_replicates(std::span<const double> rates_kg_s, int runs_ended,
                                  const ReplicateTarget& target);

}  // namespace analysis
