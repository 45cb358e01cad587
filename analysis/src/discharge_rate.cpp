#include "analysis/discharge_rate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace analysis {
namespace {

bool has_three_distinct_values(std::span<const double> values) {
  std::array<double, 2> seen{};
  std::size_t distinct = 0;
  for (const double value : values) {
    if (std::find(seen.begin(), seen.begin() + distinct, value) != seen.begin() + distinct)
      continue;
    if (distinct == seen.size()) return true;
    seen[distinct++] = value;
  }
  return false;
}

}  // namespace

std::optional<LineFit> fit_line(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size()) {
    throw std::invalid_argument("fit_line: x and y must have the same length");
  }
  const std::size_t n = x.size();
  if (n < 3 || !has_three_distinct_values(x)) return std::nullopt;

  // Sums about the means rather than raw sums: times late in a run are large compared with
  // their spread, and raw sums of squares would cancel catastrophically.
  double mean_x = 0.0;
  double mean_y = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mean_x += x[i];
    mean_y += y[i];
  }
  mean_x /= static_cast<double>(n);
  mean_y /= static_cast<double>(n);
  double sxx = 0.0;
  double sxy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mean_x) * (x[i] - mean_x);
    sxy += (x[i] - mean_x) * (y[i] - mean_y);
  }
  const double slope = sxy / sxx;
  const double intercept = mean_y - slope * mean_x;
  // Residuals summed directly, not as syy - slope * sxy, which cancels for a near-perfect line.
  double residual_sum_of_squares = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double residual = y[i] - (intercept + slope * x[i]);
    residual_sum_of_squares += residual * residual;
  }
  const double residual_variance = residual_sum_of_squares / static_cast<double>(n - 2);
  return LineFit{slope, intercept, std::sqrt(residual_variance / sxx), n};
}

std::optional<DischargeRate> discharge_rate(std::span<const double> times_s,
                                            std::span<const double> masses_kg, double window_start,
                                            double window_end) {
  if (times_s.size() != masses_kg.size()) {
    throw std::invalid_argument("discharge_rate: times_s and masses_kg must have the same length");
  }
  if (!(window_start >= 0.0 && window_start < window_end && window_end <= 1.0)) {
    throw std::invalid_argument(
        "discharge_rate: the steady window needs 0 <= window_start < window_end <= 1");
  }
  double total_mass_kg = 0.0;
  for (const double mass_kg : masses_kg) total_mass_kg += mass_kg;
  if (!(total_mass_kg > 0.0)) return std::nullopt;

  const double window_low_kg = window_start * total_mass_kg;
  const double window_high_kg = window_end * total_mass_kg;
  std::vector<double> window_times_s;
  std::vector<double> window_masses_kg;
  double cumulative_mass_kg = 0.0;
  for (std::size_t i = 0; i < times_s.size(); ++i) {
    cumulative_mass_kg += masses_kg[i];
    if (cumulative_mass_kg >= window_low_kg && cumulative_mass_kg <= window_high_kg) {
      window_times_s.push_back(times_s[i]);
      window_masses_kg.push_back(cumulative_mass_kg);
    }
  }

  const std::optional<LineFit> line = fit_line(window_times_s, window_masses_kg);
  if (!line) return std::nullopt;
  const auto [earliest_s, latest_s] =
      std::minmax_element(window_times_s.begin(), window_times_s.end());
  return DischargeRate{line->slope, line->slope_standard_error, *earliest_s, *latest_s,
                       line->points};
}

}  // namespace analysis
