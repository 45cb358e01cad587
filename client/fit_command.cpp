#include "fit_command.hpp"

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "analysis/sweep_fit.hpp"
#include "hopper/v1/service.grpc.pb.h"
#include "wire/scene_codec.hpp"

namespace hopper {
namespace {

namespace v1 = hopper::v1;
using nlohmann::ordered_json;

std::string number(double value, int digits = 4) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

std::string with_interval(const analysis::FittedParameter& p) {
  return number(p.value) + " [" + number(p.ci95_lower) + ", " + number(p.ci95_upper) + "]";
}

ordered_json parameter_json(const analysis::FittedParameter& p) {
  return {{"value", p.value},
          {"standard_error", p.standard_error},
          {"ci95", {p.ci95_lower, p.ci95_upper}}};
}

ordered_json to_json(const analysis::SweepFit& fit, std::size_t runs) {
  ordered_json j;
  j["runs"] = runs;
  j["beverloo"] = ordered_json::array();
  for (const auto& s : fit.outlet_series) {
    ordered_json series = {{"bond_number", s.bond_number}, {"half_angle_deg", s.half_angle_deg}};
    series["points"] = ordered_json::array();
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const auto& p = s.points[i];
      ordered_json point = {{"outlet_width_m", p.outlet_width_m},
                            {"rate_kg_s", p.rate_kg_s},
                            {"rate_standard_error_kg_s", p.rate_standard_error_kg_s
                                                             ? ordered_json(*p.rate_standard_error_kg_s)
                                                             : ordered_json(nullptr)},
                            {"replicates", s.replicates[i]}};
      if (s.beverloo.fit) point["residual_kg_s"] = s.beverloo.fit->residuals_kg_s[i];
      series["points"].push_back(point);
    }
    series["bulk_density_kg_m3"] = s.setup.bulk_density_kg_m3;
    if (s.beverloo.fit) {
      const auto& f = *s.beverloo.fit;
      series["C"] = parameter_json(f.discharge_coefficient);
      series["k"] = parameter_json(f.empty_annulus_coefficient);
      series["r_squared"] = f.r_squared;
      series["weighted"] = f.weighted;
    } else {
      series["error"] = s.beverloo.error;
    }
    if (s.coefficient_at_dry_k) {
      if (const auto& c = s.coefficient_at_dry_k->fit) {
        series["C_at_dry_k"] = parameter_json(c->discharge_coefficient);
      } else {
        series["C_at_dry_k_error"] = s.coefficient_at_dry_k->error;
      }
    }
    j["beverloo"].push_back(series);
  }
  j["dry_k"] = fit.dry_empty_annulus_coefficient ? ordered_json(*fit.dry_empty_annulus_coefficient)
                                                 : ordered_json(nullptr);
  if (fit.coefficient_vs_bond) {
    const auto& outcome = *fit.coefficient_vs_bond;
    ordered_json c = {{"selected", outcome.selected ? ordered_json(std::string(analysis::to_string(
                                                          outcome.candidates[*outcome.selected].form)))
                                                    : ordered_json(nullptr)},
                      {"selected_by_aic", outcome.selected_by_aic}};
    c["candidates"] = ordered_json::array();
    for (const auto& candidate : outcome.candidates) {
      ordered_json entry = {{"form", std::string(analysis::to_string(candidate.form))}};
      if (candidate.fit) {
        entry["C0"] = parameter_json(candidate.fit->dry_coefficient);
        entry[std::string(analysis::bond_parameter_symbol(candidate.form))] =
            parameter_json(candidate.fit->bond_parameter);
        entry["aic"] = candidate.fit->aic;
        entry["residuals"] = candidate.fit->residuals;
      } else {
        entry["error"] = candidate.error;
      }
      c["candidates"].push_back(entry);
    }
    if (!outcome.error.empty()) c["error"] = outcome.error;
    j["coefficient_vs_bond"] = c;
  } else {
    j["coefficient_vs_bond"] = nullptr;
  }
  j["critical_angle"] = ordered_json::array();
  for (const auto& s : fit.angle_series) {
    ordered_json series = {{"bond_number", s.bond_number}, {"outlet_width_m", s.outlet_width_m}};
    if (const auto& e = s.critical_angle.estimate) {
      series["critical_angle_deg"] = e->critical_angle_deg;
      series["plateau_rate_kg_s"] = e->plateau_rate_kg_s;
      series["threshold_rate_kg_s"] = e->threshold_rate_kg_s;
      series["plateau_angles"] = e->plateau_angle_count;
    } else {
      series["error"] = s.critical_angle.error;
    }
    j["critical_angle"].push_back(series);
  }
  j["notes"] = fit.notes;
  return j;
}

void print_text(const analysis::SweepFit& fit, std::size_t runs, std::ostream& out) {
  out << "Fits of " << runs << " runs (replicates averaged; SPEC.md section 4)\n";
  if (!fit.outlet_series.empty()) {
    out << "\nBeverloo slot law W = C rho_b sqrt(g) T (W_o - k d)^(3/2), C and k fitted, 95% CI:\n";
    for (const auto& s : fit.outlet_series) {
      out << "  Bo = " << number(s.bond_number) << ", half-angle " << number(s.half_angle_deg)
          << " deg, " << s.points.size() << " widths, rho_b = " << number(s.setup.bulk_density_kg_m3)
          << " kg/m^3: ";
      if (const auto& f = s.beverloo.fit) {
        out << "C = " << with_interval(f->discharge_coefficient)
            << ", k = " << with_interval(f->empty_annulus_coefficient) << ", R^2 = "
            << number(f->r_squared, 5) << '\n';
        for (std::size_t i = 0; i < s.points.size(); ++i) {
          out << "      W_o = " << number(s.points[i].outlet_width_m) << " m: W = "
              << number(s.points[i].rate_kg_s) << " kg/s (" << s.replicates[i]
              << " runs), residual " << number(f->residuals_kg_s[i], 3) << " kg/s\n";
        }
      } else {
        out << "not fitted: " << s.beverloo.error << '\n';
      }
    }
  }
  if (fit.dry_empty_annulus_coefficient) {
    out << "\nModified Beverloo: k held at the least cohesive series' " << number(*fit.dry_empty_annulus_coefficient)
        << "; C per Bond number:\n";
    for (const auto& s : fit.outlet_series) {
      if (!s.coefficient_at_dry_k) continue;
      out << "  Bo = " << number(s.bond_number) << ": ";
      if (const auto& c = s.coefficient_at_dry_k->fit) {
        out << "C = " << with_interval(c->discharge_coefficient) << '\n';
      } else {
        out << "not fitted: " << s.coefficient_at_dry_k->error << '\n';
      }
    }
  }
  if (fit.coefficient_vs_bond) {
    const auto& outcome = *fit.coefficient_vs_bond;
    out << "\nC(Bo), each candidate form (lower AIC is better):\n";
    for (std::size_t i = 0; i < outcome.candidates.size(); ++i) {
      const auto& candidate = outcome.candidates[i];
      out << "  " << analysis::to_string(candidate.form) << ": ";
      if (candidate.fit) {
        out << "C0 = " << with_interval(candidate.fit->dry_coefficient) << ", "
            << analysis::bond_parameter_symbol(candidate.form) << " = "
            << with_interval(candidate.fit->bond_parameter) << ", AIC = "
            << number(candidate.fit->aic);
      } else {
        out << "not fitted: " << candidate.error;
      }
      if (outcome.selected && *outcome.selected == i) {
        out << (outcome.selected_by_aic ? "  <- best by AIC" : "  <- chosen");
      }
      out << '\n';
    }
    if (!outcome.error.empty()) out << "  " << outcome.error << '\n';
  }
  if (!fit.angle_series.empty()) {
    out << "\nCritical half-angle (rate above the high-angle plateau by the threshold):\n";
    for (const auto& s : fit.angle_series) {
      out << "  Bo = " << number(s.bond_number) << ", W_o = " << number(s.outlet_width_m) << " m: ";
      if (const auto& e = s.critical_angle.estimate) {
        out << "theta_c = " << number(e->critical_angle_deg, 3) << " deg (plateau "
            << number(e->plateau_rate_kg_s) << " kg/s over " << e->plateau_angle_count
            << " angles, threshold " << number(e->threshold_rate_kg_s) << " kg/s)\n";
      } else {
        out << "not estimated: " << s.critical_angle.error << '\n';
      }
    }
  }
  for (const std::string& note : fit.notes) out << "\nnote: " << note << '\n';
}

}  // namespace

std::optional<SweepResults> fetch_sweep_results(const Connection& connection,
                                                std::int64_t sweep_id, const char* command) {
  auto client = connect_client(connection);
  if (!client) return std::nullopt;
  v1::GetResultsRequest request;
  request.set_sweep_id(sweep_id);
  SweepResults results;
  const grpc::Status status =
      client->stub->GetResults(client->context().get(), request, &results.response);
  if (!status.ok()) {
    report_rpc_error(status, command);
    return std::nullopt;
  }
  for (const auto& r : results.response.results()) {
    if (!r.has_result() || !r.result().summary().has_discharge_rate_kg_s()) continue;
    const dem::SceneParseResult parsed = wire::parse_wire_scene(r.scene());
    if (!parsed.scene) {
      std::cerr << "error: job " << r.job().job_id() << ": its scene is not valid for this client\n";
      return std::nullopt;
    }
    const dem::Scene& s = *parsed.scene;
    const auto& summary = r.result().summary();
    results.runs.push_back({s.liquid.wet ? s.liquid.bond_number : 0.0, s.hopper.outlet_width_m,
                            s.hopper.half_angle_deg, summary.discharge_rate_kg_s(),
                            summary.bulk_density_kg_m3(), s.particles.diameter_m,
                            s.hopper.thickness_m, s.gravity_m_s2});
  }
  return results;
}

int fit_command(const Connection& connection, std::int64_t sweep_id, const FitOptions& options) {
  const auto results = fetch_sweep_results(connection, sweep_id, "fit");
  if (!results) return 1;
  const std::vector<analysis::SweepRun>& runs = results->runs;
  std::optional<analysis::CoefficientBondForm> form;
  if (options.form != "best") form = analysis::parse_coefficient_bond_form(options.form);
  analysis::CriticalAngleOptions angle_options;
  angle_options.threshold_fraction = options.angle_threshold;
  const analysis::SweepFit fit = analysis::fit_sweep(runs, form, angle_options);
  if (options.json) {
    std::cout << to_json(fit, runs.size()).dump(2) << '\n';
  } else {
    print_text(fit, runs.size(), std::cout);
  }
  const bool fitted_anything = !fit.outlet_series.empty() || !fit.angle_series.empty();
  return fitted_anything ? 0 : kExitNothingToFit;
}

}  // namespace hopper
