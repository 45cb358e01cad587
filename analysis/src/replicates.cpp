#include "analysis/replicates.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "analysis/statistics.hpp"

namespace analysis {

ReplicateReview review_replicates(std::span<const double> rates_kg_s, int runs_ended,
                                  const ReplicateTarget& target) {
  ReplicateReview review;
  const auto n = static_cast<double>(rates_kg_s.size());
  double t_times_deviation_over_mean = 0;  // t(0.975, n - 1) s / |W̄|
  if (rates_kg_s.size() >= 2) {
    const double mean = std::accumulate(rates_kg_s.begin(), rates_kg_s.end(), 0.0) / n;
    double squares = 0;
    for (const double rate : rates_kg_s) squares += (rate - mean) * (rate - mean);
    review.mean_kg_s = mean;
    // A mean of 0 has no relative interval; no run that flowed has one.
    if (mean != 0) {
      const double deviation = std::sqrt(squares / (n - 1));
      t_times_deviation_over_mean = student_t_quantile(0.975, n - 1) * deviation / std::abs(mean);
      review.relative_half_width = t_times_deviation_over_mean / std::sqrt(n);
    }
  }
  const bool enough_runs = runs_ended >= target.min_runs;
  if (enough_runs && review.relative_half_width &&
      *review.relative_half_width <= target.relative_half_width) {
    review.outcome = ReplicateOutcome::reached;
    return review;
  }
  if (enough_runs && rates_kg_s.empty()) {
    review.outcome = ReplicateOutcome::no_rate;
    return review;
  }
  if (runs_ended >= target.max_runs) {
    review.outcome = ReplicateOutcome::max_reached;
    return review;
  }
  int wanted = 1;
  if (!enough_runs) {
    wanted = target.min_runs - runs_ended;
  } else if (review.relative_half_width) {
    const double ratio = t_times_deviation_over_mean / target.relative_half_width;
    const double rates_needed = std::ceil(ratio * ratio);
    wanted = static_cast<int>(std::clamp(rates_needed - n, 1.0, static_cast<double>(runs_ended)));
  }
  review.more_runs = std::min(wanted, target.max_runs - runs_ended);
  return review;
}

}  // namespace analysis
