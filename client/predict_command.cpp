#include "predict_command.hpp"

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "analysis/prediction.hpp"
#include "analysis/sweep_fit.hpp"
#include "fit_command.hpp"
#include "text/number_text.hpp"

namespace hopper {
namespace {

nlohmann::ordered_json finite_or_null(double value) {
  return std::isfinite(value) ? nlohmann::ordered_json(value) : nlohmann::ordered_json(nullptr);
}

void print_json(std::int64_t sweep_id, const analysis::Prediction& p, bool width_predicted) {
  nlohmann::ordered_json j;
  j["sweep_id"] = sweep_id;
  j["predicted"] = width_predicted ? "outlet_width_m" : "rate_kg_s";
  j["bond_number"] = p.bond_number;
  j["half_angle_deg"] = p.half_angle_deg;
  j["liquid_content"] = p.liquid_content;
  j["outlet_width_m"] = p.outlet_width_m;
  j["rate_kg_s"] = p.rate_kg_s;
  j["prediction_interval_95"] = {{"lower", finite_or_null(p.lower)},
                                 {"upper", finite_or_null(p.upper)}};
  j["degrees_of_freedom"] = p.degrees_of_freedom;
  j["correlation"] = p.correlation == analysis::PredictionCorrelation::series_beverloo
                         ? "series_beverloo"
                         : "modified_beverloo";
  j["discharge_coefficient"] = p.discharge_coefficient;
  j["empty_annulus_coefficient"] = p.empty_annulus_coefficient;
  j["correlation_text"] = p.correlation_text;
  j["extrapolated"] = !p.warnings.empty();
  j["warnings"] = p.warnings;
  std::cout << j.dump(2) << '\n';
}

void print_text(std::int64_t sweep_id, const analysis::Prediction& p, bool width_predicted) {
  std::cout << "sweep " << sweep_id << ": Bo = " << text::figure(p.bond_number) << ", half-angle "
            << text::figure(p.half_angle_deg) << " deg, liquid content "
            << text::figure(p.liquid_content) << '\n';
  if (width_predicted) {
    std::cout << "  for W = " << text::figure(p.rate_kg_s)
              << " kg/s: W_o = " << text::figure(p.outlet_width_m) << " m, 95% interval "
              << text::figure(p.lower) << " to "
              << (std::isfinite(p.upper) ? text::figure(p.upper) + " m"
                                         : "unbounded (no width excludes it)")
              << '\n';
  } else {
    std::cout << "  at W_o = " << text::figure(p.outlet_width_m)
              << " m: W = " << text::figure(p.rate_kg_s)
              << " kg/s, 95% prediction interval for one run " << text::figure(p.lower) << " to "
              << text::figure(p.upper) << " kg/s\n";
  }
  std::cout << "  correlation: " << p.correlation_text << "; t with "
            << text::significant(p.degrees_of_freedom, 3) << " degrees of freedom\n";
  for (const std::string& warning : p.warnings) std::cout << "  warning: " << warning << '\n';
}

}  // namespace

int predict_command(const Connection& connection, std::int64_t sweep_id,
                    const PredictOptions& options) {
  const auto results = fetch_sweep_results(connection, sweep_id, "predict");
  if (!results) return 1;
  // The prediction needs the fits' covariances and each series' measured setup, which the fit
  // message does not carry.
  const analysis::SweepFit fit = fit_runs(results->runs, options.fit);
  analysis::PredictionPoint point;
  point.bond_number = options.bond_number;
  point.half_angle_deg = options.half_angle_deg;
  point.liquid_content = options.liquid_content;
  const bool width_predicted = options.rate_kg_s.has_value();
  const analysis::PredictionOutcome outcome =
      width_predicted ? analysis::predict_outlet_width(fit, point, *options.rate_kg_s)
                      : analysis::predict_rate(fit, point, *options.outlet_width_m);
  if (!outcome.prediction) {
    std::cerr << "error: sweep " << sweep_id << ": " << outcome.error << '\n';
    return kExitNothingToFit;
  }
  if (options.json) {
    print_json(sweep_id, *outcome.prediction, width_predicted);
  } else {
    print_text(sweep_id, *outcome.prediction, width_predicted);
  }
  return 0;
}

}  // namespace hopper
