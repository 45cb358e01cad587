#include "analysis/sweep_fit.hpp"

#include <cmath>
#include <map>
#include <set>
#include <utility>

namespace analysis {
namespace {

// Runs keyed by two parameters, in ascending order of both (values come from the sweep's axes,
// so equal parameters are equal doubles).
using SeriesKey = std::pair<double, double>;

template <typename KeyOf>
std::map<SeriesKey, std::vector<const SweepRun*>> group(std::span<const SweepRun> runs, KeyOf key) {
  std::map<SeriesKey, std::vector<const SweepRun*>> groups;
  for (const SweepRun& run : runs) groups[key(run)].push_back(&run);
  return groups;
}

OutletSeriesFit fit_outlet_series(double bond, double angle, const std::vector<const SweepRun*>& runs) {
  OutletSeriesFit series;
  series.bond_number = bond;
  series.half_angle_deg = angle;
  std::map<double, std::vector<double>> rates_by_width;
  double density_sum = 0;
  for (const SweepRun* run : runs) {
    rates_by_width[run->outlet_width_m].push_back(run->rate_kg_s);
    density_sum += run->bulk_density_kg_m3;
  }
  for (const auto& [width, rates] : rates_by_width) {
    double mean = 0;
    for (double r : rates) mean += r;
    mean /= static_cast<double>(rates.size());
    BeverlooPoint point{width, mean, std::nullopt};
    if (rates.size() >= 2) {
      double squares = 0;
      for (double r : rates) squares += (r - mean) * (r - mean);
      const double n = static_cast<double>(rates.size());
      point.rate_standard_error_kg_s = std::sqrt(squares / (n - 1) / n);
    }
    series.points.push_back(point);
    series.replicates.push_back(static_cast<int>(rates.size()));
  }
  series.setup = {density_sum / static_cast<double>(runs.size()), runs.front()->gravity_m_s2,
                  runs.front()->slot_thickness_m, runs.front()->particle_diameter_m};
  series.beverloo = fit_beverloo_slot(series.points, series.setup);
  return series;
}

}  // namespace

SweepFit fit_sweep(std::span<const SweepRun> runs, std::optional<CoefficientBondForm> forced_form,
                   const CriticalAngleOptions& angle_options) {
  SweepFit result;
  const auto by_bond_and_angle =
      group(runs, [](const SweepRun& r) { return SeriesKey{r.bond_number, r.half_angle_deg}; });
  for (const auto& [key, series_runs] : by_bond_and_angle) {
    std::set<double> widths;
    for (const SweepRun* run : series_runs) widths.insert(run->outlet_width_m);
    if (widths.size() >= 3) {
      result.outlet_series.push_back(fit_outlet_series(key.first, key.second, series_runs));
    }
  }
  if (result.outlet_series.empty()) {
    result.notes.push_back(
        "no Beverloo fit: no series of one Bond number and half-angle has 3 or more outlet widths");
  }

  // The modified Beverloo: k from the least cohesive series at each half-angle, C per Bo with it.
  std::map<double, double> dry_k_by_angle;
  for (const OutletSeriesFit& series : result.outlet_series) {  // ascending Bo within an angle
    if (series.beverloo.fit && !dry_k_by_angle.count(series.half_angle_deg)) {
      dry_k_by_angle[series.half_angle_deg] = series.beverloo.fit->empty_annulus_coefficient.value;
    }
  }
  std::map<double, std::vector<BondCoefficient>> coefficients_by_angle;
  for (OutletSeriesFit& series : result.outlet_series) {
    const auto k = dry_k_by_angle.find(series.half_angle_deg);
    if (k == dry_k_by_angle.end()) continue;
    series.coefficient_at_dry_k = fit_discharge_coefficient(series.points, series.setup, k->second);
    if (const auto& fit = series.coefficient_at_dry_k->fit) {
      coefficients_by_angle[series.half_angle_deg].push_back(
          {series.bond_number, fit->discharge_coefficient.value,
           fit->discharge_coefficient.standard_error > 0
               ? std::optional<double>(fit->discharge_coefficient.standard_error)
               : std::nullopt});
    }
  }
  // C(Bo) at the half-angle with the most Bond numbers.
  const std::vector<BondCoefficient>* widest = nullptr;
  for (const auto& [angle, coefficients] : coefficients_by_angle) {
    if (!widest || coefficients.size() > widest->size()) {
      widest = &coefficients;
      result.dry_empty_annulus_coefficient = dry_k_by_angle.at(angle);
    }
  }
  if (widest && widest->size() >= 3) {
    result.coefficient_vs_bond = fit_coefficient_vs_bond(*widest, forced_form);
  } else if (!result.outlet_series.empty()) {
    result.notes.push_back("no C(Bo) fit: it needs C at 3 or more Bond numbers; this sweep gives " +
                           std::to_string(widest ? widest->size() : 0));
  }

  const auto by_bond_and_width =
      group(runs, [](const SweepRun& r) { return SeriesKey{r.bond_number, r.outlet_width_m}; });
  for (const auto& [key, series_runs] : by_bond_and_width) {
    std::vector<AngleRatePoint> points;
    std::set<double> angles;
    for (const SweepRun* run : series_runs) {
      points.push_back({run->half_angle_deg, run->rate_kg_s});
      angles.insert(run->half_angle_deg);
    }
    if (angles.size() >= 4) {
      result.angle_series.push_back(
          {key.first, key.second, estimate_critical_angle(points, angle_options)});
    }
  }
  if (result.angle_series.empty()) {
    result.notes.push_back(
        "no critical angle: no series of one Bond number and outlet width has 4 or more half-angles");
  }
  return result;
}

}  // namespace analysis
