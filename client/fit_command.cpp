#include "fit_command.hpp"

#include <cstdio>
#include <iostream>

#include "hopper/v1/service.grpc.pb.h"
#include "number_text.hpp"
#include "wire/fit_codec.hpp"

namespace hopper {
namespace {

namespace v1 = hopper::v1;

std::string with_interval(const v1::FittedParameter& p) {
  return text::significant(p.value(), 4) + " [" + text::significant(p.ci95_lower(), 4) + ", " +
         text::significant(p.ci95_upper(), 4) + "]";
}

// "Bo = 3.51, V/V_p = 0.01", or "dry (Bo = 0)".
std::string liquid_label(double bond, double content) {
  if (bond == 0) return "dry (Bo = 0)";
  return "Bo = " + text::significant(bond, 4) + ", V/V_p = " + text::significant(content, 4);
}

// " (2 jammed runs left out)", or nothing when the series has none.
std::string jammed_label(int jammed_runs, bool included) {
  if (jammed_runs == 0) return "";
  return " (" + std::to_string(jammed_runs) + " jammed run" + (jammed_runs == 1 ? "" : "s") +
         (included ? " included)" : " left out)");
}

void print_broken_line(std::ostream& out, const v1::AngleSeries& series) {
  if (!series.has_broken_line()) {
    out << "      broken line: not fitted: " << series.broken_line_error() << '\n';
    return;
  }
  const v1::BrokenLine& line = series.broken_line();
  out << "      broken line: theta_c = " << text::significant(line.critical_angle_deg(), 3)
      << " deg, 95% CI [" << text::significant(line.ci95_lower_deg(), 3) << ", "
      << text::significant(line.ci95_upper_deg(), 3) << "] (profile likelihood), plateau "
      << text::significant(line.plateau_rate_kg_s(), 4) << " kg/s, rising "
      << text::significant(line.slope_kg_s_per_deg(), 3) << " kg/s per degree below it\n";
  if (line.at_search_edge()) {
    out << "      the breakpoint is at the second-smallest or second-largest angle sampled: the "
           "knee may lie beyond them\n";
  }
  if (line.ci95_open_below() || line.ci95_open_above()) {
    const char* ends = !line.ci95_open_above()   ? "the smallest angle sampled"
                       : !line.ci95_open_below() ? "the largest angle sampled"
                                                 : "both ends of the sampled angles";
    out << "      the interval reaches " << ends << ": the data cannot bound the knee there\n";
  }
}

void print_text(const v1::SweepFit& fit, std::ostream& out) {
  const bool included = fit.jammed_included();
  out << "Fits of " << fit.runs() << " runs (replicates averaged; docs/physics.md, Correlations)";
  if (fit.jammed_runs() > 0) {
    out << (included ? ", jammed runs included"
                     : "; " + std::to_string(fit.jammed_runs()) +
                           " jammed runs left out (--include-jammed fits them)");
  }
  out << '\n';
  if (fit.beverloo_size() > 0) {
    out << "\nBeverloo slot law W = C rho_b sqrt(g) T (W_o - k d)^(3/2), C and k fitted, 95% CI:\n";
    for (const auto& s : fit.beverloo()) {
      out << "  " << liquid_label(s.bond_number(), s.liquid_content()) << ", half-angle "
          << text::significant(s.half_angle_deg(), 4) << " deg, " << s.points_size()
          << " widths, rho_b = " << text::significant(s.bulk_density_kg_m3(), 4) << " kg/m^3"
          << jammed_label(s.jammed_runs(), included) << ": ";
      if (s.has_beverloo()) {
        const auto& f = s.beverloo();
        out << "C = " << with_interval(f.discharge_coefficient())
            << ", k = " << with_interval(f.empty_annulus_coefficient())
            << ", R^2 = " << text::significant(f.r_squared(), 5) << '\n';
        for (const auto& point : s.points()) {
          out << "      W_o = " << text::significant(point.outlet_width_m(), 4)
              << " m: W = " << text::significant(point.rate_kg_s(), 4) << " kg/s ("
              << point.replicates() << " runs), residual "
              << text::significant(point.residual_kg_s(), 3) << " kg/s\n";
        }
      } else {
        out << "not fitted: " << s.beverloo_error() << '\n';
      }
      if (s.has_free_exponent()) {
        const auto& f = s.free_exponent();
        const bool three_halves_inside =
            f.exponent().ci95_lower() <= 1.5 && 1.5 <= f.exponent().ci95_upper();
        out << "      exponent free: n = " << with_interval(f.exponent())
            << " (C = " << with_interval(f.discharge_coefficient())
            << ", k = " << with_interval(f.empty_annulus_coefficient()) << "): 3/2 "
            << (three_halves_inside ? "inside" : "outside") << " n's interval\n";
      } else if (!s.free_exponent_error().empty()) {
        out << "      exponent free: " << s.free_exponent_error() << '\n';
      }
    }
  }
  if (fit.has_dry_k()) {
    out << "\nModified Beverloo: k held at the least cohesive series' "
        << text::significant(fit.dry_k(), 4) << "; C per Bond number:\n";
    for (const auto& s : fit.beverloo()) {
      if (s.has_coefficient_at_dry_k()) {
        out << "  " << liquid_label(s.bond_number(), s.liquid_content())
            << ": C = " << with_interval(s.coefficient_at_dry_k()) << '\n';
      } else if (!s.coefficient_at_dry_k_error().empty()) {
        out << "  " << liquid_label(s.bond_number(), s.liquid_content())
            << ": not fitted: " << s.coefficient_at_dry_k_error() << '\n';
      }
    }
  }
  if (fit.has_coefficient_vs_bond()) {
    const auto& outcome = fit.coefficient_vs_bond();
    out << "\nC(Bo), each candidate form (lower AIC is better):\n";
    for (int i = 0; i < outcome.candidates_size(); ++i) {
      const auto& candidate = outcome.candidates(i);
      out << "  " << candidate.form() << ": ";
      if (candidate.has_dry_coefficient()) {
        out << "C0 = " << with_interval(candidate.dry_coefficient()) << ", "
            << candidate.bond_parameter_name() << " = " << with_interval(candidate.bond_parameter())
            << ", AIC = " << text::significant(candidate.aic(), 4);
      } else {
        out << "not fitted: " << candidate.error();
      }
      if (outcome.has_selected() && outcome.selected() == i) {
        out << (outcome.selected_by_aic() ? "  <- best by AIC" : "  <- chosen");
      }
      out << '\n';
    }
    if (!outcome.error().empty()) out << "  " << outcome.error() << '\n';
  }
  if (fit.critical_angle_size() > 0) {
    out << "\nCritical half-angle: where the rate rises above the high-angle plateau by the "
           "threshold, and the breakpoint of the broken line through every run:\n";
    for (const auto& s : fit.critical_angle()) {
      out << "  " << liquid_label(s.bond_number(), s.liquid_content())
          << ", W_o = " << text::significant(s.outlet_width_m(), 4) << " m"
          << jammed_label(s.jammed_runs(), included) << ": ";
      if (s.has_critical_angle_deg()) {
        out << "theta_c = " << text::significant(s.critical_angle_deg(), 3) << " deg (plateau "
            << text::significant(s.plateau_rate_kg_s(), 4) << " kg/s over " << s.plateau_angles()
            << " angles, threshold " << text::significant(s.threshold_rate_kg_s(), 4) << " kg/s)\n";
        if (s.has_critical_angle_per_seed_mean_deg() &&
            s.has_critical_angle_ci95_half_width_deg()) {
          out << "      each seed alone: theta_c =";
          for (double angle : s.critical_angle_per_seed_deg())
            out << ' ' << text::significant(angle, 3);
          out << " deg, mean " << text::significant(s.critical_angle_per_seed_mean_deg(), 3)
              << " +/- " << text::significant(s.critical_angle_ci95_half_width_deg(), 2)
              << " deg (95%, " << s.critical_angle_per_seed_deg_size() << " seeds)\n";
        }
        if (!s.spread_error().empty()) out << "      " << s.spread_error() << '\n';
      } else {
        out << "not estimated: " << s.error() << '\n';
      }
      print_broken_line(out, s);
    }
  }
  if (fit.liquid_content_size() > 0) {
    out << "\nRate against liquid content (slope of W on ln(V/V_p) over the runs, 95% CI):\n";
    for (const auto& s : fit.liquid_content()) {
      out << "  Bo = " << text::significant(s.bond_number(), 4)
          << ", W_o = " << text::significant(s.outlet_width_m(), 4) << " m, half-angle "
          << text::significant(s.half_angle_deg(), 4) << " deg"
          << jammed_label(s.jammed_runs(), included) << ": ";
      if (s.has_slope_kg_s_per_ln_content()) {
        out << "dW/dln(V/V_p) = " << with_interval(s.slope_kg_s_per_ln_content()) << " kg/s\n";
      } else {
        out << "no slope: " << s.error() << '\n';
      }
      for (const auto& p : s.points()) {
        out << "      V/V_p = " << text::significant(p.liquid_content(), 4)
            << ": W = " << text::significant(p.rate_kg_s(), 4) << " kg/s";
        if (p.has_rate_standard_error_kg_s()) {
          out << " +- " << text::significant(p.rate_standard_error_kg_s(), 2)
              << " (standard error)";
        }
        out << " (" << p.replicates() << " runs)\n";
      }
    }
  }
  for (const std::string& note : fit.notes()) out << "\nnote: " << note << '\n';
}

}  // namespace

std::optional<SweepResults> fetch_sweep_results(const Connection& connection, std::int64_t sweep_id,
                                                const char* command) {
  auto fetched = fetch_results(connection, sweep_id, command);
  if (!fetched) return std::nullopt;
  SweepResults results;
  results.response = std::move(*fetched);
  wire::SweepRuns runs = wire::sweep_runs(results.response);
  if (!runs.error.empty()) {
    std::cerr << "error: " << runs.error << '\n';
    return std::nullopt;
  }
  results.runs = std::move(runs.runs);
  return results;
}

analysis::SweepFit fit_runs(std::span<const analysis::SweepRun> runs, const FitChoices& choices) {
  analysis::CriticalAngleOptions angle_options;
  angle_options.threshold_fraction = choices.angle_threshold;
  return analysis::fit_sweep(
      runs, analysis::parse_coefficient_bond_form(choices.form), angle_options,
      choices.include_jammed ? analysis::JammedRuns::included : analysis::JammedRuns::excluded);
}

std::optional<v1::SweepFit> fetch_fit(const Connection& connection, std::int64_t sweep_id,
                                      const FitChoices& choices, const char* command) {
  auto client = connect_client(connection);
  if (!client) return std::nullopt;
  v1::GetFitRequest request;
  request.set_sweep_id(sweep_id);
  request.set_form(choices.form);
  request.set_angle_threshold_fraction(choices.angle_threshold);
  request.set_include_jammed(choices.include_jammed);
  v1::SweepFit fit;
  const grpc::Status status = client->stub->GetFit(client->context().get(), request, &fit);
  if (!status.ok()) {
    client->report_error(status, command);
    return std::nullopt;
  }
  return fit;
}

int fit_command(const Connection& connection, std::int64_t sweep_id, const FitOptions& options) {
  const std::optional<v1::SweepFit> answer =
      fetch_fit(connection, sweep_id, options.choices, "fit");
  if (!answer) return 1;
  const v1::SweepFit& fit = *answer;
  if (options.json) {
    std::cout << message_json(fit);
  } else {
    print_text(fit, std::cout);
  }
  const bool fitted_anything =
      fit.beverloo_size() > 0 || fit.critical_angle_size() > 0 || fit.liquid_content_size() > 0;
  return fitted_anything ? 0 : kExitNothingToFit;
}

}  // namespace hopper
