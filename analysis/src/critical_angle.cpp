#include "analysis/critical_angle.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string_view>
#include <utility>

#include "text/number_text.hpp"

namespace analysis {
namespace {

constexpr std::size_t min_distinct_angles = 4;
constexpr std::size_t min_plateau_angles = 2;
// Runs whose angles differ by less than this (degrees) are replicates of one angle.
constexpr double same_angle_tolerance_deg = 1e-9;

CriticalAngleOutcome refuse(std::string_view reason) {
  return CriticalAngleOutcome{std::nullopt, "critical angle refused: " + std::string(reason)};
}

// The distinct angles in ascending order, each with the mean of its runs' rates.
std::vector<AngleMeanRate> average_replicates(std::span<const AngleRatePoint> points) {
  std::vector<AngleRatePoint> sorted(points.begin(), points.end());
  std::sort(sorted.begin(), sorted.end(), [](const AngleRatePoint& a, const AngleRatePoint& b) {
    return a.half_angle_deg < b.half_angle_deg;
  });
  std::vector<AngleMeanRate> angles;
  double rate_sum_kg_s = 0.0;
  for (const AngleRatePoint& point : sorted) {
    if (angles.empty() ||
        point.half_angle_deg - angles.back().half_angle_deg > same_angle_tolerance_deg) {
      if (!angles.empty()) {
        angles.back().mean_rate_kg_s =
            rate_sum_kg_s / static_cast<double>(angles.back().replicates);
      }
      angles.push_back({point.half_angle_deg, 0.0, 0});
      rate_sum_kg_s = 0.0;
    }
    rate_sum_kg_s += point.rate_kg_s;
    ++angles.back().replicates;
  }
  if (!angles.empty()) {
    angles.back().mean_rate_kg_s = rate_sum_kg_s / static_cast<double>(angles.back().replicates);
  }
  return angles;
}

// Index of the smallest plateau angle in the ascending angles.
std::size_t first_plateau_index(const std::vector<AngleMeanRate>& angles,
                                const CriticalAngleOptions& options) {
  const double smallest_deg = angles.front().half_angle_deg;
  const double largest_deg = angles.back().half_angle_deg;
  const double plateau_min_deg =
      options.plateau_min_angle_deg.value_or(largest_deg - (largest_deg - smallest_deg) / 3.0);
  std::size_t first = angles.size();
  while (first > 0 && angles[first - 1].half_angle_deg >= plateau_min_deg) --first;
  if (!options.plateau_min_angle_deg && angles.size() - first < min_plateau_angles) {
    first = angles.size() - min_plateau_angles;
  }
  return first;
}

}  // namespace

CriticalAngleOutcome estimate_critical_angle(std::span<const AngleRatePoint> points,
                                             const CriticalAngleOptions& options) {
  const double fraction = options.threshold_fraction;
  if (!(fraction > 0.0 && std::isfinite(fraction))) {
    return refuse("the threshold fraction must be finite and > 0, got " +
                  text::significant(fraction, 6));
  }
  if (options.plateau_min_angle_deg && !std::isfinite(*options.plateau_min_angle_deg)) {
    return refuse("the plateau's smallest angle must be finite, got " +
                  text::significant(*options.plateau_min_angle_deg, 6));
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const AngleRatePoint& point = points[i];
    if (!(point.half_angle_deg > 0.0 && point.half_angle_deg <= 90.0)) {
      return refuse("point " + std::to_string(i) + " has half-angle " +
                    text::significant(point.half_angle_deg, 6) +
                    " deg; half-angles lie in (0, 90]");
    }
    if (!(point.rate_kg_s > 0.0 && std::isfinite(point.rate_kg_s))) {
      return refuse("point " + std::to_string(i) + " has rate " +
                    text::significant(point.rate_kg_s, 6) +
                    " kg/s; every rate must be finite and > 0 (a jammed run has no steady rate)");
    }
  }

  std::vector<AngleMeanRate> angles = average_replicates(points);
  if (angles.size() < min_distinct_angles) {
    return refuse("needs at least 4 distinct half-angles, got " + std::to_string(angles.size()) +
                  " (from " + std::to_string(points.size()) + " runs; replicates are averaged)");
  }

  const std::size_t plateau_begin = first_plateau_index(angles, options);
  const std::size_t plateau_angle_count = angles.size() - plateau_begin;
  // The default plateau always holds at least 2 angles and, with at least 4 distinct angles,
  // leaves the smallest below it; only a chosen plateau_min_angle_deg can fail these two.
  if (plateau_angle_count < min_plateau_angles) {
    return refuse(
        "the plateau (half-angles >= " + text::significant(*options.plateau_min_angle_deg, 6) +
        " deg) holds " + std::to_string(plateau_angle_count) + " angle(s); it needs at least 2");
  }
  if (plateau_begin == 0) {
    return refuse(
        "the plateau (half-angles >= " + text::significant(*options.plateau_min_angle_deg, 6) +
        " deg) holds every angle sampled, leaving none below it to scan");
  }

  double plateau_rate_kg_s = 0.0;
  for (std::size_t i = plateau_begin; i < angles.size(); ++i) {
    plateau_rate_kg_s += angles[i].mean_rate_kg_s / static_cast<double>(plateau_angle_count);
  }
  const double threshold_rate_kg_s = plateau_rate_kg_s * (1.0 + fraction);
  for (std::size_t i = plateau_begin; i < angles.size(); ++i) {
    if (angles[i].mean_rate_kg_s > threshold_rate_kg_s) {
      return refuse("the plateau angle " + text::significant(angles[i].half_angle_deg, 6) +
                    " deg has rate " + text::significant(angles[i].mean_rate_kg_s, 6) +
                    " kg/s, above the threshold " + text::significant(threshold_rate_kg_s, 6) +
                    " kg/s: the rise begins inside the plateau (choose a larger smallest plateau "
                    "angle)");
    }
  }

  // Scan down from the smallest plateau angle.
  for (std::size_t upper = plateau_begin; upper > 0; --upper) {
    const AngleMeanRate& above = angles[upper];
    const AngleMeanRate& below = angles[upper - 1];
    if (below.mean_rate_kg_s <= threshold_rate_kg_s) continue;
    CriticalAngle estimate;
    estimate.critical_angle_deg =
        below.half_angle_deg + (threshold_rate_kg_s - below.mean_rate_kg_s) *
                                   (above.half_angle_deg - below.half_angle_deg) /
                                   (above.mean_rate_kg_s - below.mean_rate_kg_s);
    estimate.plateau_rate_kg_s = plateau_rate_kg_s;
    estimate.threshold_rate_kg_s = threshold_rate_kg_s;
    estimate.bracket_lower_angle_deg = below.half_angle_deg;
    estimate.bracket_upper_angle_deg = above.half_angle_deg;
    estimate.plateau_angle_count = plateau_angle_count;
    estimate.angles = std::move(angles);
    return CriticalAngleOutcome{std::move(estimate), ""};
  }
  return refuse("the rate never rises above the plateau (" +
                text::significant(plateau_rate_kg_s, 6) + " kg/s) by " +
                text::significant(100.0 * fraction, 6) +
                "% within the sampled angles: theta_c is below the smallest angle sampled (" +
                text::significant(angles.front().half_angle_deg, 6) + " deg)");
}

}  // namespace analysis
