#include "wire/fit_codec.hpp"

#include <set>

#include "wire/sweep_expansion.hpp"

namespace wire {
namespace {

namespace v1 = hopper::v1;

void set_parameter(const analysis::FittedParameter& from, v1::FittedParameter* to) {
  to->set_value(from.value);
  to->set_standard_error(from.standard_error);
  to->set_ci95_lower(from.ci95_lower);
  to->set_ci95_upper(from.ci95_upper);
}

// C, k, R^2 and the weighting, which the 3/2 and the free-exponent fits share.
template <class From, class To>
void set_beverloo_common(const From& from, To* to) {
  set_parameter(from.discharge_coefficient, to->mutable_discharge_coefficient());
  set_parameter(from.empty_annulus_coefficient, to->mutable_empty_annulus_coefficient());
  to->set_r_squared(from.r_squared);
  to->set_weighted(from.weighted);
}

void set_outlet_series(const analysis::OutletSeriesFit& from, v1::OutletSeries* to) {
  to->set_bond_number(from.bond_number);
  to->set_liquid_content(from.liquid_content);
  to->set_half_angle_deg(from.half_angle_deg);
  to->set_bulk_density_kg_m3(from.setup.bulk_density_kg_m3);
  to->set_gravity_m_s2(from.setup.gravity_m_s2);
  to->set_slot_thickness_m(from.setup.slot_thickness_m);
  to->set_particle_diameter_m(from.setup.particle_diameter_m);
  const auto& fit = from.beverloo.fit;
  for (std::size_t i = 0; i < from.points.size(); ++i) {
    v1::OutletPoint* point = to->add_points();
    point->set_outlet_width_m(from.points[i].outlet_width_m);
    point->set_rate_kg_s(from.points[i].rate_kg_s);
    if (const auto& se = from.points[i].rate_standard_error_kg_s)
      point->set_rate_standard_error_kg_s(*se);
    point->set_replicates(from.replicates[i]);
    if (fit) point->set_residual_kg_s(fit->residuals_kg_s[i]);
  }
  if (fit) {
    set_beverloo_common(*fit, to->mutable_beverloo());
  } else {
    to->set_beverloo_error(from.beverloo.error);
  }
  to->set_jammed_runs(from.jammed_runs);
  if (const auto& free = from.free_exponent.fit) {
    set_beverloo_common(*free, to->mutable_free_exponent());
    set_parameter(free->exponent, to->mutable_free_exponent()->mutable_exponent());
  } else {
    to->set_free_exponent_error(from.free_exponent.error);
  }
  if (from.coefficient_at_dry_k) {
    if (const auto& c = from.coefficient_at_dry_k->fit) {
      set_parameter(c->discharge_coefficient, to->mutable_coefficient_at_dry_k());
    } else {
      to->set_coefficient_at_dry_k_error(from.coefficient_at_dry_k->error);
    }
  }
}

void set_coefficient_vs_bond(const analysis::CoefficientBondFitOutcome& from,
                             v1::CoefficientVsBond* to) {
  for (const auto& candidate : from.candidates) {
    v1::CoefficientBondCandidate* c = to->add_candidates();
    c->set_form(std::string(analysis::to_string(candidate.form)));
    c->set_bond_parameter_name(std::string(analysis::bond_parameter_symbol(candidate.form)));
    if (candidate.fit) {
      set_parameter(candidate.fit->dry_coefficient, c->mutable_dry_coefficient());
      set_parameter(candidate.fit->bond_parameter, c->mutable_bond_parameter());
      c->set_aic(candidate.fit->aic);
      for (double r : candidate.fit->residuals) c->add_residuals(r);
    } else {
      c->set_error(candidate.error);
    }
  }
  if (from.selected) to->set_selected(static_cast<std::int32_t>(*from.selected));
  to->set_selected_by_aic(from.selected_by_aic);
  to->set_error(from.error);
}

void set_angle_series(const analysis::AngleSeriesFit& from, v1::AngleSeries* to) {
  to->set_bond_number(from.bond_number);
  to->set_liquid_content(from.liquid_content);
  to->set_outlet_width_m(from.outlet_width_m);
  if (const auto& e = from.critical_angle.estimate) {
    to->set_critical_angle_deg(e->critical_angle_deg);
    to->set_plateau_rate_kg_s(e->plateau_rate_kg_s);
    to->set_threshold_rate_kg_s(e->threshold_rate_kg_s);
    to->set_plateau_angles(static_cast<std::int32_t>(e->plateau_angle_count));
    for (const analysis::AngleMeanRate& a : e->angles) {
      v1::AngleMeanRate* angle = to->add_angles();
      angle->set_half_angle_deg(a.half_angle_deg);
      angle->set_mean_rate_kg_s(a.mean_rate_kg_s);
      angle->set_replicates(static_cast<std::int32_t>(a.replicates));
    }
  } else {
    to->set_error(from.critical_angle.error);
  }
  for (double angle : from.critical_angle_per_seed_deg) to->add_critical_angle_per_seed_deg(angle);
  if (from.critical_angle_per_seed_mean_deg) {
    to->set_critical_angle_per_seed_mean_deg(*from.critical_angle_per_seed_mean_deg);
  }
  if (from.critical_angle_ci95_half_width_deg) {
    to->set_critical_angle_ci95_half_width_deg(*from.critical_angle_ci95_half_width_deg);
  }
  to->set_spread_error(from.spread_error);
  to->set_jammed_runs(from.jammed_runs);
  if (const auto& line = from.broken_line.estimate) {
    v1::BrokenLine* wire = to->mutable_broken_line();
    wire->set_critical_angle_deg(line->critical_angle_deg);
    wire->set_plateau_rate_kg_s(line->plateau_rate_kg_s);
    wire->set_slope_kg_s_per_deg(line->slope_kg_s_per_deg);
    wire->set_residual_standard_deviation_kg_s(line->residual_standard_deviation_kg_s);
    wire->set_at_search_edge(line->at_search_edge);
    wire->set_ci95_lower_deg(line->ci95_lower_deg);
    wire->set_ci95_upper_deg(line->ci95_upper_deg);
    wire->set_ci95_open_below(line->ci95_open_below);
    wire->set_ci95_open_above(line->ci95_open_above);
  } else {
    to->set_broken_line_error(from.broken_line.error);
  }
}

void set_content_series(const analysis::ContentSeriesFit& from, v1::ContentSeries* to) {
  to->set_bond_number(from.bond_number);
  to->set_outlet_width_m(from.outlet_width_m);
  to->set_half_angle_deg(from.half_angle_deg);
  for (const auto& p : from.points) {
    v1::ContentPoint* point = to->add_points();
    point->set_liquid_content(p.liquid_content);
    point->set_rate_kg_s(p.rate_kg_s);
    if (p.rate_standard_error_kg_s)
      point->set_rate_standard_error_kg_s(*p.rate_standard_error_kg_s);
    point->set_replicates(p.replicates);
  }
  to->set_jammed_runs(from.jammed_runs);
  if (from.slope_kg_s_per_ln_content) {
    set_parameter(*from.slope_kg_s_per_ln_content, to->mutable_slope_kg_s_per_ln_content());
    to->set_intercept_kg_s(from.intercept_kg_s);
  }
  to->set_error(from.error);
}

}  // namespace

namespace {

// The axis keys whose values the fits model as their variables, or as replicates (seed).
bool fitted_variable(const std::string& key) {
  static const std::set<std::string> keys = {"seed",
                                             "hopper.outlet_width_m",
                                             "hopper.half_angle_deg",
                                             "liquid.content",
                                             "liquid.bond_number",
                                             "liquid.volume_ratio",
                                             "liquid.surface_tension_n_m"};
  return keys.count(key) > 0;
}

// The job's other axis values, "key=value, ..." in the axes' order.
std::string condition_of(const v1::Job& job) {
  std::string condition;
  for (const auto& p : job.parameters()) {
    if (fitted_variable(p.key())) continue;
    condition +=
        (condition.empty() ? "" : ", ") + p.key() + "=" + axis_value_text(p.key(), p.value());
  }
  return condition;
}

}  // namespace

SweepRuns sweep_runs(const v1::GetResultsResponse& results) {
  SweepRuns out;
  for (const auto& r : results.results()) {
    if (!r.has_result() || !r.result().summary().has_discharge_rate_kg_s()) continue;
    if (!r.job().has_values()) {
      out.runs.clear();
      out.error = "job " + std::to_string(r.job().job_id()) +
                  " carries no scene values: the server is older than this client (upgrade the "
                  "server), or the job's stored scene no longer parses";
      return out;
    }
    const v1::SceneValues& v = r.job().values();
    const auto& summary = r.result().summary();
    out.runs.push_back({v.bond_number(), v.outlet_width_m(), v.half_angle_deg(),
                        summary.discharge_rate_kg_s(), summary.bulk_density_kg_m3(),
                        v.particle_diameter_m(), v.slot_thickness_m(), v.gravity_m_s2(),
                        v.liquid_content(), v.seed(), summary.status() == v1::RUN_STATUS_JAMMED,
                        condition_of(r.job())});
  }
  return out;
}

v1::SweepFit to_proto(const analysis::SweepFit& fit) {
  v1::SweepFit out;
  out.set_runs(static_cast<std::int32_t>(fit.fitted_runs));
  out.set_jammed_runs(fit.jammed_runs);
  out.set_jammed_included(fit.jammed == analysis::JammedRuns::included);
  for (const auto& s : fit.outlet_series) set_outlet_series(s, out.add_beverloo());
  if (const auto dry_k = fit.dry_empty_annulus_coefficient()) out.set_dry_k(*dry_k);
  if (fit.coefficient_vs_bond)
    set_coefficient_vs_bond(*fit.coefficient_vs_bond, out.mutable_coefficient_vs_bond());
  for (const auto& s : fit.angle_series) set_angle_series(s, out.add_critical_angle());
  for (const auto& s : fit.content_series) set_content_series(s, out.add_liquid_content());
  for (const auto& note : fit.notes) out.add_notes(note);
  return out;
}

}  // namespace wire
