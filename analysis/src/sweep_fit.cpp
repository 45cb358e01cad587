#include "analysis/sweep_fit.hpp"

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <utility>

#include "analysis/statistics.hpp"

namespace analysis {
namespace {

// Runs keyed by three parameters, in ascending order (values come from the sweep's axes, so
// equal parameters are equal doubles).
using SeriesKey = std::tuple<double, double, double>;

template <typename KeyOf>
std::map<SeriesKey, std::vector<const SweepRun*>> group(std::span<const SweepRun> runs, KeyOf key) {
  std::map<SeriesKey, std::vector<const SweepRun*>> groups;
  for (const SweepRun& run : runs) groups[key(run)].push_back(&run);
  return groups;
}

// The jammed runs of the series `series` of the sweep (all of its runs, fitted or not).
template <typename KeyOf>
int jammed_runs_of(std::span<const SweepRun> runs, KeyOf key, const SeriesKey& series) {
  int jammed = 0;
  for (const SweepRun& run : runs) jammed += run.jammed && key(run) == series;
  return jammed;
}

SeriesKey bond_content_and_angle(const SweepRun& r) {
  return {r.bond_number, r.liquid_content, r.half_angle_deg};
}
SeriesKey bond_content_and_width(const SweepRun& r) {
  return {r.bond_number, r.liquid_content, r.outlet_width_m};
}
SeriesKey bond_width_and_angle(const SweepRun& r) {
  return {r.bond_number, r.outlet_width_m, r.half_angle_deg};
}

struct ReplicateMean {
  double mean = 0;
  std::optional<double> standard_error;  // the replicates' standard deviation over sqrt(n), n >= 2
};

ReplicateMean replicate_mean(const std::vector<double>& rates) {
  ReplicateMean result;
  for (double r : rates) result.mean += r;
  const auto n = static_cast<double>(rates.size());
  result.mean /= n;
  if (rates.size() >= 2) {
    double squares = 0;
    for (double r : rates) squares += (r - result.mean) * (r - result.mean);
    result.standard_error = std::sqrt(squares / (n - 1) / n);
  }
  return result;
}

OutletSeriesFit fit_outlet_series(const SeriesKey& key, const std::vector<const SweepRun*>& runs) {
  OutletSeriesFit series;
  std::tie(series.bond_number, series.liquid_content, series.half_angle_deg) = key;
  std::map<double, std::vector<double>> rates_by_width;
  double density_sum = 0;
  for (const SweepRun* run : runs) {
    rates_by_width[run->outlet_width_m].push_back(run->rate_kg_s);
    density_sum += run->bulk_density_kg_m3;
  }
  for (const auto& [width, rates] : rates_by_width) {
    const ReplicateMean mean = replicate_mean(rates);
    series.points.push_back({width, mean.mean, mean.standard_error});
    series.replicates.push_back(static_cast<int>(rates.size()));
  }
  series.setup = {density_sum / static_cast<double>(runs.size()), runs.front()->gravity_m_s2,
                  runs.front()->slot_thickness_m, runs.front()->particle_diameter_m};
  series.beverloo = fit_beverloo_slot(series.points, series.setup);
  series.free_exponent =
      fit_beverloo_slot_free_exponent(series.points, series.setup, series.beverloo);
  return series;
}

// Ordinary least squares of the runs' rates on ln(V/V_p): the slope and its interval.
ContentSeriesFit fit_content_series(const SeriesKey& key,
                                    const std::vector<const SweepRun*>& runs) {
  ContentSeriesFit series;
  std::tie(series.bond_number, series.outlet_width_m, series.half_angle_deg) = key;
  std::map<double, std::vector<double>> rates_by_content;
  for (const SweepRun* run : runs) rates_by_content[run->liquid_content].push_back(run->rate_kg_s);
  for (const auto& [content, rates] : rates_by_content) {
    const ReplicateMean mean = replicate_mean(rates);
    series.points.push_back(
        {content, mean.mean, mean.standard_error, static_cast<int>(rates.size())});
  }
  const auto n = static_cast<double>(runs.size());
  double mean_x = 0, mean_y = 0;
  for (const SweepRun* run : runs) {
    mean_x += std::log(run->liquid_content);
    mean_y += run->rate_kg_s;
  }
  mean_x /= n;
  mean_y /= n;
  double sxx = 0, sxy = 0;
  for (const SweepRun* run : runs) {
    const double dx = std::log(run->liquid_content) - mean_x;
    sxx += dx * dx;
    sxy += dx * (run->rate_kg_s - mean_y);
  }
  const double slope = sxy / sxx;
  double residual_squares = 0;
  for (const SweepRun* run : runs) {
    const double residual =
        run->rate_kg_s - mean_y - slope * (std::log(run->liquid_content) - mean_x);
    residual_squares += residual * residual;
  }
  if (runs.size() < 3) {
    series.error = "the slope needs 3 or more runs; this series has " + std::to_string(runs.size());
    return series;
  }
  const double standard_error = std::sqrt(residual_squares / (n - 2) / sxx);
  const double half_width = student_t_quantile(0.975, n - 2) * standard_error;
  series.slope_kg_s_per_ln_content = {slope, standard_error, slope - half_width,
                                      slope + half_width};
  series.intercept_kg_s = mean_y - slope * mean_x;
  return series;
}

// theta_c of each seed that ran every one of the series' `angle_count` angles, and their spread.
void spread_over_seeds(AngleSeriesFit& series, const std::vector<const SweepRun*>& runs,
                       std::size_t angle_count, const CriticalAngleOptions& options) {
  std::map<std::int64_t, std::vector<AngleRatePoint>> points_by_seed;
  for (const SweepRun* run : runs) {
    points_by_seed[run->seed].push_back({run->half_angle_deg, run->rate_kg_s});
  }
  for (const auto& [seed, points] : points_by_seed) {
    std::set<double> angles;
    for (const AngleRatePoint& p : points) angles.insert(p.half_angle_deg);
    if (angles.size() != angle_count) continue;
    const CriticalAngleOutcome own = estimate_critical_angle(points, options);
    if (!own.estimate) {
      series.critical_angle_per_seed_deg.clear();
      series.spread_error = "no spread over the seeds: seed " + std::to_string(seed) +
                            " alone gives no critical angle (" + own.error + ")";
      return;
    }
    series.critical_angle_per_seed_deg.push_back(own.estimate->critical_angle_deg);
  }
  const std::vector<double>& values = series.critical_angle_per_seed_deg;
  if (values.size() < 2) {
    series.spread_error = "no spread over the seeds: it needs 2 or more seeds that ran all " +
                          std::to_string(angle_count) + " angles; this series has " +
                          std::to_string(values.size());
    return;
  }
  const ReplicateMean mean = replicate_mean(values);
  series.critical_angle_per_seed_mean_deg = mean.mean;
  series.critical_angle_ci95_half_width_deg =
      student_t_quantile(0.975, static_cast<double>(values.size() - 1)) * *mean.standard_error;
}

}  // namespace

std::optional<double> SweepFit::dry_empty_annulus_coefficient() const {
  if (!dry_k_series) return std::nullopt;
  return outlet_series[*dry_k_series].beverloo.fit->empty_annulus_coefficient.value;
}

SweepFit fit_sweep(std::span<const SweepRun> all_runs,
                   std::optional<CoefficientBondForm> forced_form,
                   const CriticalAngleOptions& angle_options, JammedRuns jammed) {
  SweepFit result;
  result.jammed = jammed;
  std::vector<SweepRun> fitted;
  for (const SweepRun& run : all_runs) {
    result.jammed_runs += run.jammed;
    if (!run.jammed || jammed == JammedRuns::included) fitted.push_back(run);
  }
  std::set<std::string> conditions;
  for (const SweepRun& run : all_runs) conditions.insert(run.condition);
  if (conditions.size() > 1) {
    std::string listed;
    for (const std::string& condition : conditions) {
      listed += (listed.empty() ? "" : "; ") + (condition.empty() ? "none" : condition);
    }
    result.notes.push_back(
        "no fit: the runs differ in parameters that no fit models (" + listed +
        "), and the fits pool only runs that differ in seed, outlet width, half-angle, Bond "
        "number and liquid content: submit one sweep per value");
    return result;
  }
  result.fitted_runs = fitted.size();
  if (jammed == JammedRuns::excluded && result.jammed_runs > 0) {
    result.notes.push_back(std::to_string(result.jammed_runs) +
                           (result.jammed_runs == 1 ? " jammed run is" : " jammed runs are") +
                           " left out of the fits: an arch over the outlet slowed each run's flow "
                           "before it stopped it");
  }
  const std::span<const SweepRun> runs = fitted;
  for (const auto& [key, series_runs] : group(runs, bond_content_and_angle)) {
    std::set<double> widths;
    for (const SweepRun* run : series_runs) widths.insert(run->outlet_width_m);
    if (widths.size() >= 3) {
      result.outlet_series.push_back(fit_outlet_series(key, series_runs));
      result.outlet_series.back().jammed_runs =
          jammed_runs_of(all_runs, bond_content_and_angle, key);
    }
  }
  if (result.outlet_series.empty()) {
    result.notes.push_back(
        "no Beverloo fit: no series of one Bond number, liquid content and half-angle has 3 or "
        "more outlet widths");
  }

  // The modified Beverloo: k from the least cohesive series at each half-angle, C per Bo with it.
  std::map<double, std::size_t> dry_series_by_angle;
  for (std::size_t i = 0; i < result.outlet_series.size(); ++i) {  // ascending Bo within an angle
    const OutletSeriesFit& series = result.outlet_series[i];
    if (series.beverloo.fit) dry_series_by_angle.try_emplace(series.half_angle_deg, i);
  }
  // C per Bo at one half-angle and one liquid content; the dry C (content 0) belongs to every
  // content's curve, as its Bo = 0 point.
  std::map<std::pair<double, double>, std::vector<BondCoefficient>>
      coefficients;  // (angle, content)
  std::map<double, BondCoefficient> dry_coefficient_by_angle;
  for (OutletSeriesFit& series : result.outlet_series) {
    const auto dry = dry_series_by_angle.find(series.half_angle_deg);
    if (dry == dry_series_by_angle.end()) continue;
    const double dry_k =
        result.outlet_series[dry->second].beverloo.fit->empty_annulus_coefficient.value;
    series.coefficient_at_dry_k = fit_discharge_coefficient(series.points, series.setup, dry_k);
    if (const auto& fit = series.coefficient_at_dry_k->fit) {
      const BondCoefficient c{series.bond_number, fit->discharge_coefficient.value,
                              fit->discharge_coefficient.standard_error > 0
                                  ? std::optional<double>(fit->discharge_coefficient.standard_error)
                                  : std::nullopt};
      if (series.bond_number == 0) {
        dry_coefficient_by_angle[series.half_angle_deg] = c;
      } else {
        coefficients[{series.half_angle_deg, series.liquid_content}].push_back(c);
      }
    }
  }
  for (const auto& [angle, dry] : dry_coefficient_by_angle) {
    bool wet_curve = false;
    for (auto& [angle_and_content, curve] : coefficients) {
      if (angle_and_content.first != angle) continue;
      curve.insert(curve.begin(), dry);
      wet_curve = true;
    }
    if (!wet_curve) coefficients[{angle, 0.0}].push_back(dry);
  }
  // C(Bo) at the half-angle and content with the most Bond numbers.
  const std::vector<BondCoefficient>* widest = nullptr;
  for (const auto& [angle_and_content, curve] : coefficients) {
    if (!widest || curve.size() > widest->size()) {
      widest = &curve;
      result.dry_k_series = dry_series_by_angle.at(angle_and_content.first);
      std::tie(result.coefficient_vs_bond_half_angle_deg,
               result.coefficient_vs_bond_liquid_content) = angle_and_content;
    }
  }
  if (widest && widest->size() >= 3) {
    result.coefficient_vs_bond = fit_coefficient_vs_bond(*widest, forced_form);
  } else if (!result.outlet_series.empty()) {
    result.notes.push_back("no C(Bo) fit: it needs C at 3 or more Bond numbers; this sweep gives " +
                           std::to_string(widest ? widest->size() : 0));
  }

  for (const auto& [key, series_runs] : group(runs, bond_content_and_width)) {
    std::vector<AngleRatePoint> points;
    std::set<double> angles;
    for (const SweepRun* run : series_runs) {
      points.push_back({run->half_angle_deg, run->rate_kg_s});
      angles.insert(run->half_angle_deg);
    }
    if (angles.size() >= 4) {
      AngleSeriesFit series;
      std::tie(series.bond_number, series.liquid_content, series.outlet_width_m) = key;
      series.jammed_runs = jammed_runs_of(all_runs, bond_content_and_width, key);
      series.critical_angle = estimate_critical_angle(points, angle_options);
      series.broken_line = fit_broken_line_critical_angle(points);
      if (series.critical_angle.estimate) {
        spread_over_seeds(series, series_runs, angles.size(), angle_options);
      }
      result.angle_series.push_back(std::move(series));
    }
  }
  if (result.angle_series.empty()) {
    result.notes.push_back(
        "no critical angle: no series of one Bond number, liquid content and outlet width has 4 "
        "or more half-angles");
  }

  for (const auto& [key, series_runs] : group(runs, bond_width_and_angle)) {
    std::set<double> contents;
    for (const SweepRun* run : series_runs) contents.insert(run->liquid_content);
    if (std::get<0>(key) > 0 && contents.size() >= 3) {
      result.content_series.push_back(fit_content_series(key, series_runs));
      result.content_series.back().jammed_runs =
          jammed_runs_of(all_runs, bond_width_and_angle, key);
    }
  }
  return result;
}

}  // namespace analysis
