#include "analysis/prediction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <tuple>
#include <utility>

#include "analysis/statistics.hpp"
#include "text/number_text.hpp"

namespace analysis {
namespace {

// Two sweep values closer than this times max(1, |value|) are one value (they were typed as one).
constexpr double same_value_tolerance = 1e-9;

bool same(double a, double b) {
  return std::abs(a - b) <=
         same_value_tolerance * std::max(1.0, std::max(std::abs(a), std::abs(b)));
}

// The law at one Bond number, half-angle and content, with what its interval needs.
struct Correlation {
  PredictionCorrelation kind = PredictionCorrelation::series_beverloo;
  double half_angle_deg = 0;
  double liquid_content = 0;
  SlotBeverlooSetup setup;
  double discharge_coefficient = 0;
  double empty_annulus_coefficient = 0;
  double coefficient_variance = 0;
  double empty_annulus_variance = 0;
  double covariance = 0;  // cov(C, k)
  double relative_run_variance = 0;
  // Of the fit's variances; and of r where it was estimated apart from them (the modified law's,
  // pooled over the series), or 0 where it comes from the same residuals.
  double degrees_of_freedom = 0;
  double run_degrees_of_freedom = 0;
  double min_width_m = 0, max_width_m = 0;  // the widths the fit saw
  std::string text;
  std::vector<std::string> warnings;
};

// The rate and its 95% prediction interval at one width, for W_o > k d.
struct Band {
  double rate_kg_s = 0, lower_kg_s = 0, upper_kg_s = 0;
  double degrees_of_freedom = 0;
};

Band band_at(const Correlation& c, double outlet_width_m) {
  const double open_width_m =
      outlet_width_m - c.empty_annulus_coefficient * c.setup.particle_diameter_m;
  const double rate_kg_s = beverloo_slot_rate_kg_s(
      c.discharge_coefficient, c.empty_annulus_coefficient, outlet_width_m, c.setup);
  const double d_rate_d_coefficient = rate_kg_s / c.discharge_coefficient;
  const double d_rate_d_k = -1.5 * rate_kg_s * c.setup.particle_diameter_m / open_width_m;
  const double fit_variance = d_rate_d_coefficient * d_rate_d_coefficient * c.coefficient_variance +
                              2.0 * d_rate_d_coefficient * d_rate_d_k * c.covariance +
                              d_rate_d_k * d_rate_d_k * c.empty_annulus_variance;
  const double run_variance = c.relative_run_variance * rate_kg_s * rate_kg_s;
  const double variance = std::max(0.0, fit_variance) + run_variance;
  // Two independent variance estimates: Welch and Satterthwaite's effective degrees of freedom.
  const double degrees_of_freedom =
      c.run_degrees_of_freedom > 0 && variance > 0
          ? variance * variance /
                (fit_variance * fit_variance / c.degrees_of_freedom +
                 run_variance * run_variance / c.run_degrees_of_freedom)
          : c.degrees_of_freedom;
  const double half_width_kg_s =
      student_t_quantile(0.975, degrees_of_freedom) * std::sqrt(variance);
  return {rate_kg_s, rate_kg_s - half_width_kg_s, rate_kg_s + half_width_kg_s, degrees_of_freedom};
}

// r of prediction.hpp, one run's variance over the rate squared, with its degrees of freedom.
struct RunScatter {
  double relative_variance = 0;
  double degrees_of_freedom = 0;
  bool from_replicates = false;  // pure error, independent of the fit's residuals
};

RunScatter run_scatter(const OutletSeriesFit& series) {
  const BeverlooFit& fit = *series.beverloo.fit;
  const std::size_t n = series.points.size();
  RunScatter scatter;
  double pooled = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::optional<double>& se_kg_s = series.points[i].rate_standard_error_kg_s;
    if (series.replicates[i] < 2 || !se_kg_s) continue;
    const double replicates = series.replicates[i];
    const double run_variance_kg2_s2 = replicates * *se_kg_s * *se_kg_s;
    pooled += (replicates - 1) * run_variance_kg2_s2 / std::pow(series.points[i].rate_kg_s, 2);
    scatter.degrees_of_freedom += replicates - 1;
  }
  if (scatter.degrees_of_freedom > 0) {
    scatter.relative_variance = pooled / scatter.degrees_of_freedom;
    scatter.from_replicates = true;
    return scatter;
  }
  double mean_inverse_replicates = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double fitted_kg_s = series.points[i].rate_kg_s - fit.residuals_kg_s[i];
    pooled += std::pow(fit.residuals_kg_s[i] / fitted_kg_s, 2);
    mean_inverse_replicates += 1.0 / series.replicates[i] / static_cast<double>(n);
  }
  scatter.degrees_of_freedom = static_cast<double>(fit.degrees_of_freedom);
  scatter.relative_variance = pooled / scatter.degrees_of_freedom / mean_inverse_replicates;
  return scatter;
}

std::pair<double, double> width_range(const OutletSeriesFit& series) {
  double lowest = std::numeric_limits<double>::infinity(), highest = 0;
  for (const BeverlooPoint& p : series.points) {
    lowest = std::min(lowest, p.outlet_width_m);
    highest = std::max(highest, p.outlet_width_m);
  }
  return {lowest, highest};
}

std::string list_of(const std::set<double>& values) {
  std::string text;
  for (const double v : values) text += (text.empty() ? "" : ", ") + text::figure(v);
  return text;
}

bool matches(const std::optional<double>& asked, double value) {
  return !asked || same(*asked, value);
}

std::optional<Correlation> series_correlation(const OutletSeriesFit& series) {
  if (!series.beverloo.fit) return std::nullopt;
  const BeverlooFit& fit = *series.beverloo.fit;
  Correlation c;
  c.kind = PredictionCorrelation::series_beverloo;
  c.half_angle_deg = series.half_angle_deg;
  c.liquid_content = series.liquid_content;
  c.setup = series.setup;
  c.discharge_coefficient = fit.discharge_coefficient.value;
  c.empty_annulus_coefficient = fit.empty_annulus_coefficient.value;
  c.coefficient_variance = std::pow(fit.discharge_coefficient.standard_error, 2);
  c.empty_annulus_variance = std::pow(fit.empty_annulus_coefficient.standard_error, 2);
  c.covariance = fit.coefficient_covariance;
  const RunScatter scatter = run_scatter(series);
  c.relative_run_variance = scatter.relative_variance;
  c.run_degrees_of_freedom = scatter.from_replicates ? scatter.degrees_of_freedom : 0.0;
  c.degrees_of_freedom = static_cast<double>(fit.degrees_of_freedom);
  std::tie(c.min_width_m, c.max_width_m) = width_range(series);
  c.text = "Beverloo fit of the series at Bo = " + text::figure(series.bond_number) +
           ", half-angle " + text::figure(series.half_angle_deg) +
           " deg: C = " + text::figure(c.discharge_coefficient) +
           ", k = " + text::figure(c.empty_annulus_coefficient) + " (" +
           std::to_string(fit.points) + " widths)";
  return c;
}

// The modified Beverloo at Bo, or why not.
std::optional<Correlation> modified_correlation(const SweepFit& fit, double bond_number,
                                                std::string& error) {
  if (!fit.coefficient_vs_bond || !fit.coefficient_vs_bond->selected) {
    error = fit.coefficient_vs_bond ? fit.coefficient_vs_bond->error
                                    : "the sweep has no C(Bo) fit (it needs C at 3 or more Bond "
                                      "numbers at one half-angle)";
    return std::nullopt;
  }
  const CoefficientBondCandidate& chosen =
      fit.coefficient_vs_bond->candidates[*fit.coefficient_vs_bond->selected];
  const CoefficientBondFit& curve = *chosen.fit;
  const OutletSeriesFit& dry = fit.outlet_series[*fit.dry_k_series];
  const BeverlooFit& dry_fit = *dry.beverloo.fit;

  // The series C(Bo) was fitted from, by Bo: the dry one and those at its angle and content.
  std::vector<const OutletSeriesFit*> curve_series;
  for (const OutletSeriesFit& s : fit.outlet_series) {
    const bool on_curve =
        same(s.half_angle_deg, fit.coefficient_vs_bond_half_angle_deg) &&
        (s.bond_number == 0 || same(s.liquid_content, fit.coefficient_vs_bond_liquid_content)) &&
        s.coefficient_at_dry_k && s.coefficient_at_dry_k->fit;
    if (on_curve) curve_series.push_back(&s);
  }
  if (curve_series.empty()) {
    error = "no outlet series carries the C(Bo) curve's coefficients";
    return std::nullopt;
  }
  std::sort(curve_series.begin(), curve_series.end(),
            [](const auto* a, const auto* b) { return a->bond_number < b->bond_number; });
  // The two series bracketing Bo (one and the same beyond the range), for the bulk density and r.
  const OutletSeriesFit* below = curve_series.front();
  const OutletSeriesFit* above = curve_series.back();
  for (const OutletSeriesFit* s : curve_series) {
    if (s->bond_number <= bond_number) below = s;
  }
  for (auto it = curve_series.rbegin(); it != curve_series.rend(); ++it) {
    if ((*it)->bond_number >= bond_number) above = *it;
  }

  Correlation c;
  c.kind = PredictionCorrelation::modified_beverloo;
  c.half_angle_deg = fit.coefficient_vs_bond_half_angle_deg;
  c.liquid_content = bond_number == 0 ? 0.0 : fit.coefficient_vs_bond_liquid_content;
  c.setup = below->setup;
  if (above != below) {
    const double share =
        (bond_number - below->bond_number) / (above->bond_number - below->bond_number);
    c.setup.bulk_density_kg_m3 +=
        share * (above->setup.bulk_density_kg_m3 - below->setup.bulk_density_kg_m3);
  }
  const CoefficientEstimate coefficient = coefficient_on_curve(chosen.form, curve, bond_number);
  c.discharge_coefficient = coefficient.value;
  c.coefficient_variance =
      coefficient.standard_error * coefficient.standard_error + curve.new_point_variance;
  c.empty_annulus_coefficient = dry_fit.empty_annulus_coefficient.value;
  double pooled_run_variance = 0;
  for (const OutletSeriesFit* s : curve_series) {
    if (!s->beverloo.fit) continue;
    const RunScatter scatter = run_scatter(*s);
    pooled_run_variance += scatter.degrees_of_freedom * scatter.relative_variance;
    c.run_degrees_of_freedom += scatter.degrees_of_freedom;
  }
  if (c.run_degrees_of_freedom > 0) {
    c.relative_run_variance = pooled_run_variance / c.run_degrees_of_freedom;
  }
  c.degrees_of_freedom = static_cast<double>(curve.degrees_of_freedom);
  c.min_width_m = std::numeric_limits<double>::infinity();
  for (const OutletSeriesFit* s : curve_series) {
    const auto [lowest, highest] = width_range(*s);
    c.min_width_m = std::min(c.min_width_m, lowest);
    c.max_width_m = std::max(c.max_width_m, highest);
  }
  const double lowest_bond = curve_series.front()->bond_number;
  const double highest_bond = curve_series.back()->bond_number;
  if (bond_number < lowest_bond || bond_number > highest_bond) {
    c.warnings.push_back("Bo = " + text::figure(bond_number) +
                         " lies outside the Bond numbers C(Bo) " + "was fitted to (" +
                         text::figure(lowest_bond) + " to " + text::figure(highest_bond) +
                         "): extrapolated");
  }
  c.text = "modified Beverloo: C(Bo) " + std::string(to_string(chosen.form)) +
           " (C0 = " + text::figure(curve.dry_coefficient.value) + ", " +
           std::string(bond_parameter_symbol(chosen.form)) + " = " +
           text::figure(curve.bond_parameter.value) +
           ") gives C = " + text::figure(c.discharge_coefficient) +
           ", k = " + text::figure(c.empty_annulus_coefficient) +
           " of the series at Bo = " + text::figure(dry.bond_number) + ", half-angle " +
           text::figure(fit.coefficient_vs_bond_half_angle_deg) + " deg";
  return c;
}

// The series at the point when there is exactly one, else the modified law at the point.
std::optional<Correlation> correlation_at(const SweepFit& fit, const PredictionPoint& point,
                                          std::string& error) {
  std::vector<const OutletSeriesFit*> exact;
  std::set<double> angles;
  for (const OutletSeriesFit& s : fit.outlet_series) {
    angles.insert(s.half_angle_deg);
    if (same(s.bond_number, point.bond_number) && matches(point.half_angle_deg, s.half_angle_deg) &&
        matches(point.liquid_content, s.liquid_content)) {
      exact.push_back(&s);
    }
  }
  if (fit.outlet_series.empty()) {
    error =
        "the sweep has no Beverloo fit: no series of one Bond number, liquid content and "
        "half-angle has 3 or more outlet widths";
    return std::nullopt;
  }
  if (exact.size() > 1) {
    std::set<double> exact_angles, contents;
    for (const OutletSeriesFit* s : exact) {
      exact_angles.insert(s->half_angle_deg);
      contents.insert(s->liquid_content);
    }
    error = exact_angles.size() > 1
                ? "the sweep has series at Bo = " + text::figure(point.bond_number) +
                      " for several half-angles (" + list_of(exact_angles) + " deg): give one"
                : "the sweep has series at Bo = " + text::figure(point.bond_number) +
                      " for several liquid contents (" + list_of(contents) + "): give one";
    return std::nullopt;
  }
  if (exact.size() == 1) {
    if (auto c = series_correlation(*exact.front())) return c;
    error = "the series at Bo = " + text::figure(point.bond_number) +
            " has no Beverloo fit: " + exact.front()->beverloo.error;
    return std::nullopt;
  }
  std::string modified_error;
  if (auto c = modified_correlation(fit, point.bond_number, modified_error)) {
    const bool angle_ok = matches(point.half_angle_deg, fit.coefficient_vs_bond_half_angle_deg);
    const bool content_ok = point.bond_number == 0 ||
                            matches(point.liquid_content, fit.coefficient_vs_bond_liquid_content);
    if (angle_ok && content_ok) return c;
    error = "C(Bo) was fitted at half-angle " +
            text::figure(fit.coefficient_vs_bond_half_angle_deg) + " deg and liquid content " +
            text::figure(fit.coefficient_vs_bond_liquid_content) +
            " only, and no series has Bo = " + text::figure(point.bond_number) +
            " at the point asked (series' half-angles: " + list_of(angles) + " deg)";
    return std::nullopt;
  }
  std::set<double> bonds;
  for (const OutletSeriesFit& s : fit.outlet_series) bonds.insert(s.bond_number);
  error = "no series has Bo = " + text::figure(point.bond_number) +
          " (the series have Bo = " + list_of(bonds) + ") and " + modified_error;
  return std::nullopt;
}

// The prediction's fields that do not depend on what was predicted, and the width's warning.
Prediction describe(const Correlation& c, double bond_number, double outlet_width_m) {
  Prediction p;
  p.bond_number = bond_number;
  p.outlet_width_m = outlet_width_m;
  p.half_angle_deg = c.half_angle_deg;
  p.liquid_content = c.liquid_content;
  p.correlation = c.kind;
  p.discharge_coefficient = c.discharge_coefficient;
  p.empty_annulus_coefficient = c.empty_annulus_coefficient;
  p.correlation_text = c.text;
  p.warnings = c.warnings;
  if (outlet_width_m < c.min_width_m * (1 - same_value_tolerance) ||
      outlet_width_m > c.max_width_m * (1 + same_value_tolerance)) {
    p.warnings.push_back(
        "W_o = " + text::figure(outlet_width_m) + " m lies outside the outlet widths fitted (" +
        text::figure(c.min_width_m) + " to " + text::figure(c.max_width_m) + " m): extrapolated");
  }
  return p;
}

PredictionOutcome refused(const std::string& why) {
  return {std::nullopt, "no prediction: " + why};
}

}  // namespace

PredictionOutcome predict_rate(const SweepFit& fit, const PredictionPoint& point,
                               double outlet_width_m) {
  std::string error;
  const std::optional<Correlation> c = correlation_at(fit, point, error);
  if (!c) return refused(error);
  const double no_flow_width_m = c->empty_annulus_coefficient * c->setup.particle_diameter_m;
  if (!(outlet_width_m > no_flow_width_m)) {
    return refused("W_o = " + text::figure(outlet_width_m) + " m is at or below k d = " +
                   text::figure(no_flow_width_m) + " m, where the Beverloo law has no flow");
  }
  Prediction p = describe(*c, point.bond_number, outlet_width_m);
  const Band band = band_at(*c, outlet_width_m);
  p.rate_kg_s = band.rate_kg_s;
  p.degrees_of_freedom = band.degrees_of_freedom;
  p.lower = band.lower_kg_s;
  p.upper = band.upper_kg_s;
  return {std::move(p), ""};
}

PredictionOutcome predict_outlet_width(const SweepFit& fit, const PredictionPoint& point,
                                       double rate_kg_s) {
  std::string error;
  const std::optional<Correlation> c = correlation_at(fit, point, error);
  if (!c) return refused(error);
  const double no_flow_width_m = c->empty_annulus_coefficient * c->setup.particle_diameter_m;
  const double width_m = beverloo_slot_outlet_width_m(
      c->discharge_coefficient, c->empty_annulus_coefficient, rate_kg_s, c->setup);

  // Both ends of the band rise with the width (the upper always; the lower wherever it is above
  // the rate, which is all the bisection asks of it), so each crossing is found by bisection.
  const auto crossing = [&](double low_m, double high_m, auto band_edge) {
    for (int i = 0; i < 200 && high_m - low_m > 1e-12 * high_m; ++i) {
      const double middle_m = 0.5 * (low_m + high_m);
      (band_edge(band_at(*c, middle_m)) < rate_kg_s ? low_m : high_m) = middle_m;
    }
    return 0.5 * (low_m + high_m);
  };
  const double lower_m =
      crossing(no_flow_width_m, width_m, [](const Band& b) { return b.upper_kg_s; });
  double upper_m = std::numeric_limits<double>::infinity();
  double search_m = width_m;
  for (int doubling = 0; doubling < 40; ++doubling) {
    search_m = no_flow_width_m + 2.0 * (search_m - no_flow_width_m);
    if (band_at(*c, search_m).lower_kg_s > rate_kg_s) {
      upper_m = crossing(width_m, search_m, [](const Band& b) { return b.lower_kg_s; });
      break;
    }
  }
  Prediction p = describe(*c, point.bond_number, width_m);
  p.rate_kg_s = rate_kg_s;
  p.degrees_of_freedom = band_at(*c, width_m).degrees_of_freedom;
  p.lower = lower_m;
  p.upper = upper_m;
  return {std::move(p), ""};
}

}  // namespace analysis
