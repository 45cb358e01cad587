#include "run_report.hpp"

#include "analysis/discharge_rate.hpp"
#include "dem/version.hpp"
#include "text/number_text.hpp"
#include "wire/scene_hash.hpp"

namespace hopper {

nlohmann::ordered_json run_summary_json(const dem::Scene& scene, const dem::RunResult& r) {
  nlohmann::ordered_json j;
  j["scene"] = scene.name;
  j["scene_hash"] = wire::scene_hash(scene);
  j["solver_version"] = dem::solver_version();
  j["source_revision"] = dem::source_revision();
  j["status"] = dem::to_string(r.status);
  j["end_reason"] = dem::to_string(r.end_reason);
  j["message"] = r.message;
  j["particles"] = r.particles;
  j["fidelity"] = dem::to_string(scene.fidelity);
  j["time_step_fraction"] = scene.numerics.time_step_fraction;
  j["time_step_fraction_from"] = dem::time_step_fraction_source(scene);
  j["dt_s"] = r.time_step_s;
  j["steps"] = r.fill_steps + r.discharge_steps;
  j["fill_steps"] = r.fill_steps;
  j["discharge_steps"] = r.discharge_steps;
  j["neighbor_rebuilds"] = r.neighbor_rebuilds;
  j["threads"] = r.threads;
  j["wall_s"] = r.wall_s;
  j["particle_steps_per_s"] = r.particle_steps_per_s;
  j["discharge_particle_steps_per_s"] = r.discharge_particle_steps_per_s;
  j["fill_time_s"] = r.fill_time_s;
  j["settled"] = r.settled;
  j["filled_mass_kg"] = r.filled_mass_kg;
  j["bulk_density_kg_m3"] = r.bulk_density_kg_m3 > 0 ? nlohmann::ordered_json(r.bulk_density_kg_m3)
                                                     : nlohmann::ordered_json(nullptr);
  j["settled_mean_overlap_fraction"] = r.settled_mean_overlap_fraction;
  j["settled_max_overlap_fraction"] = r.settled_max_overlap_fraction;
  j["max_overlap_fraction"] = r.max_overlap_fraction;
  nlohmann::ordered_json liquid = nullptr;
  if (scene.liquid.wet) {
    const auto& l = scene.liquid;
    liquid = {{"surface_tension_n_m", l.surface_tension_n_m},
              {"bond_number", l.bond_number},
              {"contact_angle_deg", l.contact_angle_deg},
              {"content", l.content},
              {"volume_ratio", l.volume_ratio},
              {"bridge_volume_m3", l.bridge_volume_m3(0.5 * scene.particles.diameter_m)},
              {"rupture_distance_m", dem::bridge_rupture_distance_m(scene)},
              {"viscosity_pa_s", l.viscosity_pa_s},
              {"min_gap_m", l.min_gap_m},
              {"bridges_at_gate_opening", r.bridges_at_gate_opening},
              {"max_bridges", r.max_bridges}};
  }
  j["liquid"] = liquid;
  j["discharge_time_s"] = r.discharge_time_s;
  j["discharged_mass_kg"] = r.discharged_mass_kg;
  j["discharged_particles"] = r.discharged_particles;
  const auto rate = analysis::discharge_rate(r.exit_times_s, r.exit_masses_kg,
                                             scene.discharge.steady_window_start,
                                             scene.discharge.steady_window_end);
  j["discharge_rate_kg_s"] = rate ? nlohmann::ordered_json(rate->rate_kg_s) : nullptr;
  j["discharge_rate_standard_error_kg_s"] =
      rate ? nlohmann::ordered_json(rate->standard_error_kg_s) : nullptr;
  j["rate_window_s"] =
      rate ? nlohmann::ordered_json::array({rate->window_start_s, rate->window_end_s})
           : nlohmann::ordered_json(nullptr);
  j["rate_points"] = rate ? rate->points : 0;
  return j;
}

}  // namespace hopper
