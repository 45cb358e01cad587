#include "analysis/critical_angle.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string_view>
#include <utility>

#include "analysis/statistics.hpp"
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

// Why the points cannot be fitted, or empty.
std::string invalid_point(std::span<const AngleRatePoint> points) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    const AngleRatePoint& point = points[i];
    if (!(point.half_angle_deg > 0.0 && point.half_angle_deg <= 90.0)) {
      return "point " + std::to_string(i) + " has half-angle " +
             text::significant(point.half_angle_deg, 6) + " deg; half-angles lie in (0, 90]";
    }
    if (!(point.rate_kg_s > 0.0 && std::isfinite(point.rate_kg_s))) {
      return "point " + std::to_string(i) + " has rate " + text::significant(point.rate_kg_s, 6) +
             " kg/s; every rate must be finite and > 0 (a jammed run has no steady rate)";
    }
  }
  return "";
}

// The runs sorted by angle and cut into groups of one distinct angle each: group g is
// sorted[begin[g], begin[g + 1]).
struct AngleGroups {
  std::vector<AngleRatePoint> sorted;
  std::vector<std::size_t> begin;  // one more than the groups; the last is sorted.size()
  std::size_t count() const { return begin.size() - 1; }
  double angle_deg(std::size_t group) const { return sorted[begin[group]].half_angle_deg; }
  std::size_t runs(std::size_t group) const { return begin[group + 1] - begin[group]; }
};

AngleGroups group_by_angle(std::span<const AngleRatePoint> points) {
  AngleGroups groups{{points.begin(), points.end()}, {}};
  std::sort(groups.sorted.begin(), groups.sorted.end(),
            [](const AngleRatePoint& a, const AngleRatePoint& b) {
              return a.half_angle_deg < b.half_angle_deg;
            });
  for (std::size_t i = 0; i < groups.sorted.size(); ++i) {
    if (i == 0 ||
        groups.sorted[i].half_angle_deg - groups.sorted[groups.begin.back()].half_angle_deg >
            same_angle_tolerance_deg) {
      groups.begin.push_back(i);
    }
  }
  groups.begin.push_back(groups.sorted.size());
  return groups;
}

// The distinct angles in ascending order, each with the mean of its runs' rates.
std::vector<AngleMeanRate> average_replicates(std::span<const AngleRatePoint> points) {
  const AngleGroups groups = group_by_angle(points);
  std::vector<AngleMeanRate> angles;
  for (std::size_t g = 0; g < groups.count(); ++g) {
    double rate_sum_kg_s = 0.0;
    for (std::size_t i = groups.begin[g]; i < groups.begin[g + 1]; ++i) {
      rate_sum_kg_s += groups.sorted[i].rate_kg_s;
    }
    angles.push_back(
        {groups.angle_deg(g), rate_sum_kg_s / static_cast<double>(groups.runs(g)), groups.runs(g)});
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
  if (const std::string invalid = invalid_point(points); !invalid.empty()) return refuse(invalid);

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

namespace {

// The runs of one distinct angle, as the least-squares sums need them. Rates are taken relative
// to the mean of all runs, so that the sums of squares keep their digits.
struct AngleSums {
  double angle_deg = 0;
  double runs = 0;
  double rate_sum = 0;      // sum of (W - reference), kg/s
  double rate_squares = 0;  // sum of (W - reference)^2, kg^2/s^2
};

struct BrokenLineFit {
  double breakpoint_deg = 0;
  double plateau_rate = 0;  // relative to the reference, kg/s
  double slope_kg_s_per_deg = 0;
  double residual_squares = std::numeric_limits<double>::infinity();
};

// Least squares with the breakpoint held at breakpoint_deg: W = W_p + s x, x = max(0, theta_c -
// theta).
BrokenLineFit fit_at_breakpoint(std::span<const AngleSums> sums, double breakpoint_deg) {
  double n = 0, sx = 0, sxx = 0, sy = 0, syy = 0, sxy = 0;
  for (const AngleSums& a : sums) {
    const double x = std::max(0.0, breakpoint_deg - a.angle_deg);
    n += a.runs;
    sx += a.runs * x;
    sxx += a.runs * x * x;
    sy += a.rate_sum;
    syy += a.rate_squares;
    sxy += x * a.rate_sum;
  }
  const double cxx = sxx - sx * sx / n;
  const double cxy = sxy - sx * sy / n;
  const double cyy = syy - sy * sy / n;
  BrokenLineFit fit;
  fit.breakpoint_deg = breakpoint_deg;
  fit.slope_kg_s_per_deg = cxy / cxx;
  fit.plateau_rate = (sy - fit.slope_kg_s_per_deg * sx) / n;
  fit.residual_squares = std::max(0.0, cyy - cxy * cxy / cxx);
  return fit;
}

// The unconstrained fit with the angles [0, last_rising] on the rising line and the rest on the
// plateau; nullopt unless the two meet strictly between angle last_rising and the next, rising.
std::optional<BrokenLineFit> fit_between(std::span<const AngleSums> sums, std::size_t last_rising) {
  double n = 0, st = 0, stt = 0, sy = 0, syy = 0, sty = 0;
  for (std::size_t g = 0; g <= last_rising; ++g) {
    const AngleSums& a = sums[g];
    n += a.runs;
    st += a.runs * a.angle_deg;
    stt += a.runs * a.angle_deg * a.angle_deg;
    sy += a.rate_sum;
    syy += a.rate_squares;
    sty += a.angle_deg * a.rate_sum;
  }
  double plateau_n = 0, plateau_sy = 0, plateau_syy = 0;
  for (std::size_t g = last_rising + 1; g < sums.size(); ++g) {
    plateau_n += sums[g].runs;
    plateau_sy += sums[g].rate_sum;
    plateau_syy += sums[g].rate_squares;
  }
  const double ctt = stt - st * st / n;
  const double cty = sty - st * sy / n;
  const double line_slope = cty / ctt;  // dW/dtheta: negative on a rise toward small angles
  if (!(line_slope < 0.0)) return std::nullopt;
  const double line_intercept = (sy - line_slope * st) / n;
  const double plateau_rate = plateau_sy / plateau_n;
  const double breakpoint_deg = (plateau_rate - line_intercept) / line_slope;
  if (!(breakpoint_deg > sums[last_rising].angle_deg &&
        breakpoint_deg < sums[last_rising + 1].angle_deg)) {
    return std::nullopt;
  }
  BrokenLineFit fit;
  fit.breakpoint_deg = breakpoint_deg;
  fit.plateau_rate = plateau_rate;
  fit.slope_kg_s_per_deg = -line_slope;
  fit.residual_squares = std::max(0.0, (syy - sy * sy / n) - cty * cty / ctt) +
                         std::max(0.0, plateau_syy - plateau_sy * plateau_sy / plateau_n);
  return fit;
}

// The least-squares broken line over breakpoints from the second to the second-last angle.
BrokenLineFit fit_broken_line(std::span<const AngleSums> sums) {
  BrokenLineFit best;
  const auto consider = [&best](const BrokenLineFit& fit) {
    if (fit.residual_squares < best.residual_squares) best = fit;
  };
  for (std::size_t g = 1; g + 1 < sums.size(); ++g)
    consider(fit_at_breakpoint(sums, sums[g].angle_deg));
  for (std::size_t last_rising = 1; last_rising + 2 < sums.size(); ++last_rising) {
    if (const auto fit = fit_between(sums, last_rising)) consider(*fit);
  }
  return best;
}

AngleSums sums_of(double angle_deg, std::span<const double> relative_rates) {
  AngleSums sums{angle_deg, static_cast<double>(relative_rates.size()), 0.0, 0.0};
  for (double r : relative_rates) {
    sums.rate_sum += r;
    sums.rate_squares += r * r;
  }
  return sums;
}

BrokenLineAngleOutcome refuse_broken_line(std::string_view reason) {
  return BrokenLineAngleOutcome{std::nullopt,
                                "broken-line critical angle refused: " + std::string(reason)};
}

// The profile-likelihood interval (see the header): the hull of the breakpoints whose residuals
// stay within residual_limit, found on a grid of profile_grid_steps over the sampled range and
// its two ends refined by bisection.
void profile_interval(std::span<const AngleSums> sums, double residual_limit,
                      BrokenLineAngle& estimate) {
  constexpr int profile_grid_steps = 4000;
  constexpr int bisection_steps = 60;
  const double smallest_deg = sums.front().angle_deg;
  const double largest_deg = sums.back().angle_deg;
  const double step_deg = (largest_deg - smallest_deg) / profile_grid_steps;
  // At the smallest angle itself no run is on the rise; just above it, the first angle's runs
  // alone are, and the residuals have their limit there.
  const double scan_begin_deg = smallest_deg + 1e-9 * (largest_deg - smallest_deg);
  const auto inside = [&](double breakpoint_deg) {
    return fit_at_breakpoint(sums, breakpoint_deg).residual_squares <= residual_limit;
  };
  double lower_deg = estimate.critical_angle_deg;
  double upper_deg = estimate.critical_angle_deg;
  for (int k = 0; k <= profile_grid_steps; ++k) {
    const double t = k == 0 ? scan_begin_deg : smallest_deg + k * step_deg;
    if (!inside(t)) continue;
    lower_deg = std::min(lower_deg, t);
    upper_deg = std::max(upper_deg, t);
  }
  const auto refine = [&](double in_deg, double out_deg) {
    for (int i = 0; i < bisection_steps; ++i) {
      const double middle_deg = 0.5 * (in_deg + out_deg);
      (inside(middle_deg) ? in_deg : out_deg) = middle_deg;
    }
    return in_deg;
  };
  estimate.ci95_open_below = lower_deg <= scan_begin_deg;
  estimate.ci95_open_above = upper_deg >= largest_deg;
  estimate.ci95_lower_deg = estimate.ci95_open_below
                                ? smallest_deg
                                : refine(lower_deg, std::max(scan_begin_deg, lower_deg - step_deg));
  estimate.ci95_upper_deg = estimate.ci95_open_above
                                ? largest_deg
                                : refine(upper_deg, std::min(largest_deg, upper_deg + step_deg));
}

}  // namespace

BrokenLineAngleOutcome fit_broken_line_critical_angle(std::span<const AngleRatePoint> points) {
  if (const std::string invalid = invalid_point(points); !invalid.empty()) {
    return refuse_broken_line(invalid);
  }
  const AngleGroups groups = group_by_angle(points);
  if (groups.count() < min_distinct_angles) {
    return refuse_broken_line("needs at least 4 distinct half-angles, got " +
                              std::to_string(groups.count()) + " (from " +
                              std::to_string(points.size()) + " runs)");
  }
  double reference_kg_s = 0.0;
  for (const AngleRatePoint& p : points) {
    reference_kg_s += p.rate_kg_s / static_cast<double>(points.size());
  }
  std::vector<AngleSums> sums;
  std::vector<double> relative_rates;
  for (std::size_t g = 0; g < groups.count(); ++g) {
    relative_rates.clear();
    for (std::size_t i = groups.begin[g]; i < groups.begin[g + 1]; ++i) {
      relative_rates.push_back(groups.sorted[i].rate_kg_s - reference_kg_s);
    }
    sums.push_back(sums_of(groups.angle_deg(g), relative_rates));
  }
  const BrokenLineFit fit = fit_broken_line(sums);
  if (!(fit.slope_kg_s_per_deg > 0.0)) {
    return refuse_broken_line("the best broken line does not rise toward small angles (slope " +
                              text::significant(fit.slope_kg_s_per_deg, 3) +
                              " kg/s per degree): no critical angle within the sampled angles");
  }
  BrokenLineAngle estimate;
  estimate.critical_angle_deg = fit.breakpoint_deg;
  estimate.plateau_rate_kg_s = reference_kg_s + fit.plateau_rate;
  estimate.slope_kg_s_per_deg = fit.slope_kg_s_per_deg;
  const auto residual_degrees_of_freedom = static_cast<double>(points.size() - 3);
  estimate.residual_standard_deviation_kg_s =
      std::sqrt(fit.residual_squares / residual_degrees_of_freedom);
  estimate.at_search_edge = fit.breakpoint_deg == groups.angle_deg(1) ||
                            fit.breakpoint_deg == groups.angle_deg(groups.count() - 2);
  const double t = student_t_quantile(0.975, residual_degrees_of_freedom);
  profile_interval(sums, fit.residual_squares * (1.0 + t * t / residual_degrees_of_freedom),
                   estimate);
  return BrokenLineAngleOutcome{std::move(estimate), ""};
}

}  // namespace analysis
