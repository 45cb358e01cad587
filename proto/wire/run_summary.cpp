#include "wire/run_summary.hpp"

#include "dem/version.hpp"
#include "wire/run_enums.hpp"
#include "wire/scene_hash.hpp"
#include "wire/steady_rate.hpp"

namespace wire {

hopper::v1::RunSummary run_summary(const dem::Scene& scene, const dem::RunResult& r,
                                   const hopper::v1::DischargeEvents& events) {
  hopper::v1::RunSummary s;
  s.set_scene(scene.name);
  s.set_scene_hash(scene_hash(scene));
  s.set_solver_version(dem::solver_version());
  s.set_source_revision(dem::source_revision());
  s.set_status(to_proto(r.status));
  s.set_end_reason(to_proto(r.end_reason));
  s.set_message(r.message);
  s.set_particles(r.particles);
  s.set_fidelity(dem::to_string(scene.fidelity));
  s.set_time_step_fraction(scene.numerics.time_step_fraction);
  s.set_time_step_fraction_from(dem::time_step_fraction_source(scene));
  s.set_dt_s(r.time_step_s);
  s.set_steps(r.fill_steps + r.discharge_steps);
  s.set_fill_steps(r.fill_steps);
  s.set_discharge_steps(r.discharge_steps);
  s.set_neighbor_rebuilds(r.neighbor_rebuilds);
  s.set_threads(r.threads);
  s.set_wall_s(r.wall_s);
  s.set_particle_steps_per_s(r.particle_steps_per_s);
  s.set_discharge_particle_steps_per_s(r.discharge_particle_steps_per_s);
  s.set_fill_time_s(r.fill_time_s);
  s.set_settled(r.settled);
  s.set_filled_mass_kg(r.filled_mass_kg);
  s.set_bulk_density_kg_m3(r.bulk_density_kg_m3);
  s.set_settled_mean_overlap_fraction(r.settled_mean_overlap_fraction);
  s.set_settled_max_overlap_fraction(r.settled_max_overlap_fraction);
  s.set_max_overlap_fraction(r.max_overlap_fraction);
  s.set_max_bridges(r.max_bridges);
  if (scene.liquid.wet) {
    const dem::LiquidSpec& l = scene.liquid;
    s.set_bond_number(l.bond_number);
    s.set_surface_tension_n_m(l.surface_tension_n_m);
    hopper::v1::LiquidSummary& liquid = *s.mutable_liquid();
    liquid.set_contact_angle_deg(l.contact_angle_deg);
    liquid.set_content(l.content);
    liquid.set_volume_ratio(l.volume_ratio);
    liquid.set_bridge_volume_m3(l.bridge_volume_m3(0.5 * scene.particles.diameter_m));
    liquid.set_rupture_distance_m(dem::bridge_rupture_distance_m(scene));
    liquid.set_viscosity_pa_s(l.viscosity_pa_s);
    liquid.set_min_gap_m(l.min_gap_m);
    liquid.set_bridges_at_gate_opening(r.bridges_at_gate_opening);
  }
  s.set_discharge_time_s(r.discharge_time_s);
  s.set_discharged_mass_kg(r.discharged_mass_kg);
  s.set_discharged_particles(r.discharged_particles);
  read_steady_rate(events, scene.discharge.steady_window_start, scene.discharge.steady_window_end,
                   s);
  for (const dem::MassSample& sample : r.samples) {
    auto* point = s.add_curve();
    point->set_time_s(sample.time_s);
    point->set_discharged_mass_kg(sample.discharged_mass_kg);
    point->set_particles_left(sample.particles_left);
    point->set_bridges(sample.bridges);
  }
  return s;
}

}  // namespace wire
