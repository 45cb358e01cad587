#include "plot/sweep_figures.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "analysis/beverloo.hpp"
#include "analysis/modified_beverloo.hpp"
#include "text/number_text.hpp"
#include "wire/sweep_expansion.hpp"

namespace hopper::plot {
namespace {

namespace v1 = hopper::v1;
using wire::parameter_text;

// The series' legend names: the Bond number, and the liquid content only where the figure's wet
// series differ in it; one shared content goes into the title instead, so that legend entries
// stay short enough to show their fitted constants whole.
class LiquidLabels {
 public:
  template <typename SeriesList>
  explicit LiquidLabels(const SeriesList& list) {
    for (const auto& series : list) {
      if (series.bond_number() != 0) contents_.insert(series.liquid_content());
    }
  }
  std::string of(double bond, double content) const {
    if (bond == 0) return "dry";
    std::string label = "Bo = " + text::significant(bond, 4);
    if (contents_.size() > 1) label += ", V/Vp " + text::significant(content, 4);
    return label;
  }
  // ", wet at V/V_p = X" for a title when every wet series has one content X; else nothing.
  std::string title_suffix() const {
    return contents_.size() == 1 ? ", wet at V/V_p = " + text::significant(*contents_.begin(), 4)
                                 : "";
  }

 private:
  std::set<double> contents_;
};

// Axis values in a legend's few characters: "Bo 3.5, W_o 0.0112, seed 2".
std::string short_parameters(const v1::Job& job) {
  static const std::map<std::string, std::string> symbols = {
      {"liquid.bond_number", "Bo"},
      {"liquid.surface_tension_n_m", "gamma"},
      {"liquid.content", "V/Vp"},
      {"liquid.volume_ratio", "V/R^3"},
      {"hopper.outlet_width_m", "W_o"},
      {"hopper.half_angle_deg", "theta"},
      {"seed", "seed"}};
  std::string text;
  for (const auto& p : job.parameters()) {
    if (!text.empty()) text += ", ";
    const auto symbol = symbols.find(p.key());
    text += symbol == symbols.end() ? p.key() : symbol->second;
    text += ' ';
    text += parameter_text(p.key(), p.value());
  }
  return text;
}

// A fitted curve drawn as a line of many points over [low, high].
template <typename Law>
Series curve(std::string label, double low, double high, Law law) {
  Series s;
  s.label = std::move(label);
  constexpr int kPoints = 100;
  for (int i = 0; i <= kPoints; ++i) {
    const double x = low + (high - low) * i / kPoints;
    s.x.push_back(x);
    s.y.push_back(law(x));
  }
  return s;
}

Figure discharge_curves(const v1::GetResultsResponse& response) {
  Figure figure;
  figure.title = "Discharged mass M(t)";
  figure.x_label = "time since the gate opened t (s)";
  figure.y_label = "discharged mass M (kg)";
  figure.y_from_zero = true;
  for (const auto& r : response.results()) {
    if (!r.has_result()) continue;
    Series s;
    s.label = short_parameters(r.job());
    for (const auto& point : r.result().summary().curve()) {
      s.x.push_back(point.time_s());
      s.y.push_back(point.discharged_mass_kg());
    }
    figure.series.push_back(std::move(s));
  }
  return figure;
}

Figure rate_vs_outlet(const v1::SweepFit& fit) {
  Figure figure;
  const LiquidLabels labels(fit.beverloo());
  figure.title =
      "Discharge rate vs outlet width, Beverloo fit per Bond number" + labels.title_suffix();
  figure.x_label = "outlet width W_o (m)";
  figure.y_label = "discharge rate W (kg/s)";
  figure.y_from_zero = true;
  for (const auto& series : fit.beverloo()) {
    const std::string name = labels.of(series.bond_number(), series.liquid_content());
    Series data;
    data.label = name + " (runs)";
    data.style = Series::Style::markers;
    for (const auto& p : series.points()) {
      data.x.push_back(p.outlet_width_m());
      data.y.push_back(p.rate_kg_s());
      data.y_error.push_back(p.rate_standard_error_kg_s());  // 0 when unset
    }
    figure.series.push_back(std::move(data));
    // An older server's fit carries no g, T or d: its curve cannot be drawn, its points can.
    const bool has_setup = series.gravity_m_s2() > 0 && series.slot_thickness_m() > 0 &&
                           series.particle_diameter_m() > 0;
    if (series.has_beverloo() && has_setup) {
      const double c = series.beverloo().discharge_coefficient().value(),
                   k = series.beverloo().empty_annulus_coefficient().value();
      const analysis::SlotBeverlooSetup setup{series.bulk_density_kg_m3(), series.gravity_m_s2(),
                                              series.slot_thickness_m(),
                                              series.particle_diameter_m()};
      const double low =
          std::max(k * setup.particle_diameter_m, 0.9 * series.points(0).outlet_width_m());
      figure.series.push_back(
          curve(name + " fit: C = " + text::significant(c, 3) + ", k = " + text::significant(k, 3),
                low, 1.05 * series.points(series.points_size() - 1).outlet_width_m(),
                [&](double w) { return analysis::beverloo_slot_rate_kg_s(c, k, w, setup); }));
      figure.series.back().colour_of_previous = true;
    }
  }
  return figure;
}

std::optional<Figure> coefficient_vs_bond(const v1::SweepFit& fit) {
  Figure figure;
  figure.title = "Discharge coefficient C vs Bond number (k held at the dry value)";
  figure.x_label = "Bond number Bo";
  figure.y_label = "discharge coefficient C (bars: 95% CI)";
  Series data;
  data.label = "C per Bond number";
  data.style = Series::Style::markers;
  for (const auto& series : fit.beverloo()) {
    if (!series.has_coefficient_at_dry_k()) continue;
    const auto& c = series.coefficient_at_dry_k();
    data.x.push_back(series.bond_number());
    data.y.push_back(c.value());
    data.y_error.push_back(c.ci95_upper() - c.value());
  }
  if (data.x.size() < 2) return std::nullopt;
  const double high = data.x.back();
  figure.series.push_back(std::move(data));
  const v1::CoefficientVsBond& fitted = fit.coefficient_vs_bond();
  const v1::CoefficientBondCandidate* candidate =
      fitted.has_selected() && fitted.selected() >= 0 &&
              fitted.selected() < fitted.candidates_size()
          ? &fitted.candidates(fitted.selected())
          : nullptr;
  // A form this build does not know (a newer server's) is shown by its points only.
  const auto form =
      candidate ? analysis::parse_coefficient_bond_form(candidate->form()) : std::nullopt;
  if (form) {
    figure.series.push_back(curve(candidate->form() + " fit", 0, high, [&](double bond) {
      return analysis::coefficient_at_bond(*form, candidate->dry_coefficient().value(),
                                           candidate->bond_parameter().value(), bond);
    }));
    figure.series.back().colour_of_previous = true;
  }
  return figure;
}

std::optional<Figure> rate_vs_angle(const v1::SweepFit& fit) {
  if (fit.critical_angle().empty()) return std::nullopt;
  Figure figure;
  const LiquidLabels labels(fit.critical_angle());
  figure.title =
      "Discharge rate vs hopper half-angle, critical angle per Bond number" + labels.title_suffix();
  figure.x_label = "half-angle theta (degrees)";
  figure.y_label = "discharge rate W (kg/s)";
  figure.y_from_zero = true;
  for (const auto& series : fit.critical_angle()) {
    // An older server's fit carries no angles: nothing to draw the series from.
    if (!series.has_critical_angle_deg() || series.angles().empty()) continue;
    Series data;
    const std::string name = labels.of(series.bond_number(), series.liquid_content());
    data.label = name;
    data.style = Series::Style::line_and_markers;
    for (const auto& a : series.angles()) {
      data.x.push_back(a.half_angle_deg());
      data.y.push_back(a.mean_rate_kg_s());
    }
    figure.series.push_back(std::move(data));
    std::string label =
        "theta_c " + text::significant(series.critical_angle_deg(), 3) + " (" + name;
    if (series.has_critical_angle_per_seed_mean_deg() &&
        series.has_critical_angle_ci95_half_width_deg()) {
      label += "; seeds " + text::significant(series.critical_angle_per_seed_mean_deg(), 3) +
               " +/- " + text::significant(series.critical_angle_ci95_half_width_deg(), 3);
    }
    label += ")";
    figure.markers.push_back({series.critical_angle_deg(), std::move(label)});
    if (series.has_broken_line()) {
      const v1::BrokenLine& line = series.broken_line();
      Series fitted;
      // The interval is in hopper fit's table: the legend has room for the breakpoint only.
      fitted.label =
          "broken line (" + name + ") " + text::significant(line.critical_angle_deg(), 3);
      fitted.style = Series::Style::line;
      fitted.colour_of_previous = true;
      const double smallest_deg = series.angles(0).half_angle_deg();
      fitted.x = {smallest_deg, line.critical_angle_deg(),
                  series.angles(series.angles_size() - 1).half_angle_deg()};
      fitted.y = {line.plateau_rate_kg_s() +
                      line.slope_kg_s_per_deg() * (line.critical_angle_deg() - smallest_deg),
                  line.plateau_rate_kg_s(), line.plateau_rate_kg_s()};
      figure.series.push_back(std::move(fitted));
    }
  }
  if (figure.series.empty()) return std::nullopt;
  return figure;
}

// x is log10(V/V_p): the study's contents span a factor of 50.
std::optional<Figure> rate_vs_content(const v1::SweepFit& fit) {
  if (fit.liquid_content().empty()) return std::nullopt;
  Figure figure;
  figure.title = "Discharge rate vs liquid content, with the fit W = a + b ln(V/Vp)";
  figure.x_label = "liquid content log10(V/Vp) (V/Vp: bridge over particle volume)";
  figure.y_label = "discharge rate W (kg/s; bars: standard error)";
  for (const auto& series : fit.liquid_content()) {
    // Legends hold about 30 characters: the outlet is in the title's sweep, the Bo here.
    const std::string label = "Bo " + text::significant(series.bond_number(), 4);
    Series data;
    data.label = label + ": mean of seeds";
    data.style = Series::Style::markers;
    for (const auto& p : series.points()) {
      data.x.push_back(std::log10(p.liquid_content()));
      data.y.push_back(p.rate_kg_s());
      data.y_error.push_back(p.rate_standard_error_kg_s());  // 0 when unset
    }
    figure.series.push_back(std::move(data));
    if (series.has_slope_kg_s_per_ln_content()) {
      const double slope = series.slope_kg_s_per_ln_content().value();
      figure.series.push_back(
          curve(label + ": b = " + text::significant(slope, 4) + " kg/s",
                std::log10(series.points(0).liquid_content()),
                std::log10(series.points(series.points_size() - 1).liquid_content()),
                [&](double log_content) {
                  return series.intercept_kg_s() + slope * log_content * std::log(10.0);
                }));
      figure.series.back().colour_of_previous = true;
    }
  }
  return figure;
}

}  // namespace

std::vector<NamedFigure> sweep_figures(const v1::GetResultsResponse& results,
                                       const v1::SweepFit& fit) {
  std::vector<NamedFigure> figures;
  figures.push_back({"discharge-curves", discharge_curves(results)});
  if (!fit.beverloo().empty()) figures.push_back({"rate-vs-outlet-width", rate_vs_outlet(fit)});
  if (auto f = coefficient_vs_bond(fit)) figures.push_back({"coefficient-vs-bond", std::move(*f)});
  if (auto f = rate_vs_angle(fit)) figures.push_back({"rate-vs-half-angle", std::move(*f)});
  if (auto f = rate_vs_content(fit)) figures.push_back({"rate-vs-liquid-content", std::move(*f)});
  return figures;
}

}  // namespace hopper::plot
