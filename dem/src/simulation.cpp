#include "dem/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "checkpoint_header.hpp"
#include "dem/system.hpp"
#include "fill.hpp"
#include "hopper_geometry.hpp"
#include "state_io.hpp"
#include "text/number_text.hpp"

namespace dem {

const char* to_string(Phase phase) {
  return phase == Phase::fill ? "fill" : "discharge";
}

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::completed:
      return "completed";
    case RunStatus::jammed:
      return "jammed";
    case RunStatus::diverged:
      return "diverged";
    case RunStatus::cancelled:
      return "cancelled";
  }
  return "unknown";
}

const char* to_string(EndReason reason) {
  switch (reason) {
    case EndReason::empty:
      return "empty";
    case EndReason::mass_fraction:
      return "mass_fraction";
    case EndReason::time_limit:
      return "time_limit";
    case EndReason::flow_stopped:
      return "flow_stopped";
    case EndReason::jammed:
      return "jammed";
    case EndReason::diverged:
      return "diverged";
    case EndReason::cancelled:
      return "cancelled";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;

// The energy check's margin over a phase's initial energy, for integration noise (check_energy).
constexpr double kEnergyNoiseAllowance = 1.05;
// Contacts per particle in the bound on what bridges can add: the coordination number of a dense
// random packing of spheres.
constexpr double kContactsPerParticle = 6;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

SystemConfig system_config(const Scene& s, const SolverOptions& options) {
  SystemConfig c;
  c.contact_model = s.material.contact_model;
  c.youngs_modulus_pa = s.material.youngs_modulus_pa;
  c.poisson_ratio = s.material.poisson_ratio;
  c.normal_stiffness_n_m = s.material.normal_stiffness_n_m;
  c.particle_particle = s.material.particle_particle;
  c.particle_wall = s.material.particle_wall;
  if (s.liquid.wet) {
    const double nominal_radius = 0.5 * s.particles.diameter_m;
    c.liquid.surface_tension_n_m = s.liquid.surface_tension_n_m;
    c.liquid.contact_angle_rad = s.liquid.contact_angle_deg * std::numbers::pi / 180;
    c.liquid.bridge_volume_m3 = s.liquid.bridge_volume_m3(nominal_radius);
    c.liquid.reference_radius_m = nominal_radius;
    c.liquid.viscosity_pa_s = s.liquid.viscosity_pa_s;
    c.liquid.min_gap_m = s.liquid.min_gap_m;
  }
  c.gravity_m_s2 = s.gravity_m_s2;
  c.time_step_s = time_step_s(s);
  c.neighbor_skin_m = s.numerics.neighbor_skin_m;
  const double d_max = s.particles.diameter_m * (1 + s.particles.diameter_spread);
  c.domain.min_m = {-0.5 * s.hopper.bin_width_m, 0, -s.discharge.removal_depth_m - d_max};
  c.domain.max_m = {0.5 * s.hopper.bin_width_m, s.hopper.thickness_m,
                    s.hopper.bin_height_m + d_max};
  c.periodic_y = s.hopper.thickness_boundary == ThicknessBoundary::periodic;
  // A sharp lip's curvature is infinite; a lip not given (an infinite radius) bridges as a face.
  const double lip_radius_m = s.liquid.outlet_lip_radius_m;
  const double lip_curvature_1_m = !s.liquid.wet       ? 0.0
                                   : lip_radius_m == 0 ? std::numeric_limits<double>::infinity()
                                                       : 1 / lip_radius_m;
  c.segment_walls = HopperGeometry::segment_walls(s.hopper, lip_curvature_1_m);
  c.plane_walls = HopperGeometry::plane_walls(s.hopper);
  c.sink_z_m = -s.discharge.removal_depth_m;
  c.max_overlap_fraction = s.numerics.max_overlap_fraction;
  c.reorder_in_space = true;
  c.vector_width = options.vector_width;
  c.threads = options.threads;
  return c;
}

}  // namespace

struct Simulation::Engine {
  Scene scene;
  ParticleSystem system;
  double dt;
  std::int64_t sample_steps;
  std::int64_t frame_steps;  // 0: no frames
  double energy_reference_z_m;
  std::int64_t health_steps;
  double settle_energy_j;    // mean kinetic energy per particle below which the bed has settled
  double min_settle_time_s;  // before the top layer could have fallen, a low energy means nothing

  // Where the run stands between two stops of its loop: with the system and the result so far,
  // all a checkpoint holds.
  struct LoopState {
    bool started = false;  // the fill is placed
    Phase phase = Phase::fill;
    std::int64_t phase_start_step = 0;
    std::int64_t particle_steps = 0;
    std::int64_t discharge_particle_steps = 0;
    double last_exit_time_s = 0;
    std::int64_t next_health = 0, next_sample = 0, next_frame = 0;
    double energy_limit_j = 0;
    double cohesion_allowance_j = 0;
    // Wall time of the attempts before this one (a run resumed from a checkpoint), s.
    double earlier_wall_s = 0, earlier_discharge_wall_s = 0;
  } loop;
  RunResult result;

  Engine(const Scene& s, const SolverOptions& options)
      : scene(s),
        system(system_config(s, options)),
        dt(time_step_s(s)),
        sample_steps(std::max<std::int64_t>(1, std::llround(s.output.sample_interval_s / dt))),
        frame_steps(s.output.vtk_interval_s > 0
                        ? std::max<std::int64_t>(1, std::llround(s.output.vtk_interval_s / dt))
                        : 0),
        energy_reference_z_m(system.config().domain.min_m.z),
        health_steps(s.numerics.health_check_interval_steps),
        settle_energy_j(s.fill.settle_kinetic_energy_ratio * particle_mass_kg(s) * s.gravity_m_s2 *
                        s.particles.diameter_m) {
    const double fall_height_m = FillLattice(s).top_height_m(s.particles.count) -
                                 HopperGeometry::transition_height_m(s.hopper);
    min_settle_time_s =
        std::sqrt(2 * std::max(fall_height_m, s.particles.diameter_m) / s.gravity_m_s2);
  }

  void start();
  // The run's loop: fill until the bed settles (or the fill's time is up), open the gate,
  // discharge until one of discharge_end's rules holds; health checks, samples, frames and
  // checkpoints at the loop's stops.
  RunResult run(RunObserver* observer);

  struct RunEnd {
    RunStatus status;
    EndReason reason;
  };
  // The discharge's stop rules, in the order they are checked: the first that holds ends it.
  std::optional<RunEnd> discharge_end(double phase_time_s) const;
  // The fill is over at `step`: its figures go into the result and the discharge starts there.
  void open_gate(bool settled, std::int64_t step, double fill_time_s);

  Checkpoint checkpoint(double wall_s, double discharge_wall_s) const;
  void read_checkpoint(StateReader& in);

  ParticleView view(Phase phase, double time_s) const {
    return {phase, time_s, system, HopperGeometry::kGateWall, scene.hopper.thickness_m};
  }

  // Kinetic plus gravitational energy can only fall in a dissipative system (every contact law
  // here dissipates or conserves); growth beyond integration noise is numerical blow-up. A liquid
  // bridge can add energy only while it pulls touching surfaces into overlap, at most its
  // largest force over the largest allowed overlap per contact (cohesion_allowance_j).
  std::optional<HealthIssue> check_energy() const {
    const double energy =
        system.kinetic_energy_j() + system.potential_energy_j(energy_reference_z_m);
    if (energy <= loop.energy_limit_j) return std::nullopt;
    std::size_t fastest = 0;
    double fastest_speed2 = -1;
    for (std::size_t i = 0; i < system.size(); ++i) {
      const double speed2 = system.vx()[i] * system.vx()[i] + system.vy()[i] * system.vy()[i] +
                            system.vz()[i] * system.vz()[i];
      if (speed2 > fastest_speed2) fastest_speed2 = speed2, fastest = i;
    }
    return HealthIssue{system.steps_taken(), system.ids()[fastest],
                       "kinetic + potential energy " + text::significant(energy, 4) +
                           " J exceeds the limit " + text::significant(loop.energy_limit_j, 4) +
                           " J, 105% of the phase's initial energy plus what bridges could add "
                           "(fastest particle " +
                           text::significant(std::sqrt(fastest_speed2), 4) + " m/s)"};
  }

  double bulk_density_kg_m3() const {
    const double d = scene.particles.diameter_m;
    const double half_width = 0.5 * scene.hopper.bin_width_m - 3 * d;
    const double z_low = HopperGeometry::transition_height_m(scene.hopper) + 3 * d;
    double z_top = z_low;
    for (double z : system.z()) z_top = std::max(z_top, z);
    const double z_high = z_top - 4 * d;
    if (half_width < d || z_high - z_low < 2 * d) return 0;
    double solid_volume = 0;
    for (std::size_t i = 0; i < system.size(); ++i) {
      const double x = system.x()[i], z = system.z()[i], r = system.radius()[i];
      if (std::abs(x) < half_width && z > z_low && z < z_high) {
        solid_volume += 4.0 / 3.0 * std::numbers::pi * r * r * r;
      }
    }
    const double box_volume = 2 * half_width * (z_high - z_low) * scene.hopper.thickness_m;
    return scene.particles.density_kg_m3 * solid_volume / box_volume;
  }

  // A stopped flow with a particle centred over the opening is an arch; without one, what is
  // left is the heel that a flat or shallow hopper keeps.
  bool particle_over_outlet() const {
    const double half_outlet = 0.5 * scene.hopper.outlet_width_m;
    for (std::size_t i = 0; i < system.size(); ++i) {
      if (std::abs(system.x()[i]) < half_outlet - system.radius()[i] && system.z()[i] > 0) {
        return true;
      }
    }
    return false;
  }
};

Simulation::Simulation(const Scene& scene, SolverOptions options)
    : engine_(std::make_unique<Engine>(scene, options)) {}
Simulation::~Simulation() = default;

RunResult Simulation::run(RunObserver* observer) {
  return engine_->run(observer);
}

namespace {

// Every field of a run's progress beside its particles, in order, walked by the checkpoint's
// writer and its reader alike (a StateWriter or a StateReader), so that no field is written
// without being read.
void transfer_progress(auto& io, auto& loop, auto& r) {
  io.field(loop.phase);
  io.field(loop.phase_start_step);
  io.field(loop.particle_steps);
  io.field(loop.discharge_particle_steps);
  io.field(loop.last_exit_time_s);
  io.field(loop.next_health);
  io.field(loop.next_sample);
  io.field(loop.next_frame);
  io.field(loop.energy_limit_j);
  io.field(loop.cohesion_allowance_j);
  io.field(loop.earlier_wall_s);
  io.field(loop.earlier_discharge_wall_s);
  io.field(r.particles);
  io.field(r.filled_mass_kg);
  io.field(r.fill_steps);
  io.field(r.fill_time_s);
  io.field(r.settled);
  io.field(r.bulk_density_kg_m3);
  io.field(r.settled_mean_overlap_fraction);
  io.field(r.settled_max_overlap_fraction);
  io.field(r.bridges_at_gate_opening);
  io.field(r.max_bridges);
  io.field(r.discharged_mass_kg);
  io.field(r.discharged_particles);
  io.field(r.exit_times_s);
  io.field(r.exit_masses_kg);
  io.field(r.samples);
}

}  // namespace

// wall_s and discharge_wall_s: what this attempt and the ones before it have spent, s; the attempt
// that continues adds its own.
Checkpoint Simulation::Engine::checkpoint(double wall_s, double discharge_wall_s) const {
  LoopState saved = loop;
  saved.earlier_wall_s = wall_s;
  saved.earlier_discharge_wall_s = discharge_wall_s;
  StateWriter payload;
  transfer_progress(payload, saved, result);
  system.write_state(payload);

  Checkpoint c;
  c.phase = loop.phase;
  c.step = system.steps_taken();
  c.time_s = static_cast<double>(c.step - loop.phase_start_step) * dt;
  c.bytes = checkpoint_header(scene, system.config().threads, payload.bytes());
  c.bytes += payload.bytes();
  return c;
}

void Simulation::Engine::read_checkpoint(StateReader& in) {
  loop.started = true;
  transfer_progress(in, loop, result);
  if (loop.phase != Phase::fill && loop.phase != Phase::discharge) {
    throw CorruptState("the phase is neither fill nor discharge");
  }
  const RunResult& r = result;
  if (r.exit_masses_kg.size() != r.exit_times_s.size() ||
      static_cast<std::int64_t>(r.exit_times_s.size()) != r.discharged_particles) {
    throw CorruptState("the discharge record's lengths disagree");
  }
  system.read_state(in);
  const std::int64_t step = system.steps_taken();
  // The loop's next stops lie ahead of the step it stopped at, within one interval of each.
  const bool stops_ahead =
      step > 0 && loop.next_health > step && loop.next_health <= step + health_steps &&
      loop.next_sample > step && loop.next_sample <= step + sample_steps &&
      (frame_steps == 0 || (loop.next_frame > step && loop.next_frame <= step + frame_steps)) &&
      loop.phase_start_step >= 0 && loop.phase_start_step <= step;
  if (!stops_ahead) throw CorruptState("the loop's next stops are not ahead of its step");
  if (in.remaining() != 0) throw CorruptState("bytes follow the state");
}

std::optional<std::string> Simulation::restore(std::string_view bytes) {
  const Scene& scene = engine_->scene;
  const int threads = engine_->system.config().threads;
  const CheckedCheckpoint checked = check_checkpoint_header(bytes, scene, threads);
  if (checked.refusal) return checked.refusal;
  try {
    // A fresh engine takes the state, so a refusal half-way leaves this one as it was.
    auto restored = std::make_unique<Engine>(
        scene,
        SolverOptions{.vector_width = engine_->system.config().vector_width, .threads = threads});
    StateReader state(checked.state);
    restored->read_checkpoint(state);
    engine_ = std::move(restored);
    return std::nullopt;
  } catch (const CorruptState& e) {
    return std::string("the checkpoint is corrupt: ") + e.what();
  }
}

// Places the fill and sets the loop's first stops and the energy bound of the fill.
void Simulation::Engine::start() {
  const FillLattice lattice(scene);
  for (const PlacedParticle& p : lattice.place()) {
    system.add_particle(p.position_m, {}, p.radius_m, scene.particles.density_kg_m3);
  }
  result.particles = static_cast<std::int64_t>(system.size());
  result.filled_mass_kg = system.total_mass_kg();
  if (scene.liquid.wet) {
    // The bridge force at contact (its largest), between two of the largest particles or one and a
    // face, as the kernel computes it, over the largest overlap the health check allows.
    const double r = 0.5 * scene.particles.diameter_m * (1 + scene.particles.diameter_spread);
    const double largest_bridge_force =
        std::max(system.pair_capillary_force_n(0, 0.5 * r), system.wall_capillary_force_n(0, r, 0));
    loop.cohesion_allowance_j = kContactsPerParticle * static_cast<double>(system.size()) *
                                largest_bridge_force * scene.numerics.max_overlap_fraction * 2 * r;
  }
  loop.energy_limit_j = kEnergyNoiseAllowance * system.potential_energy_j(energy_reference_z_m) +
                        loop.cohesion_allowance_j;
  loop.next_health = health_steps;
  loop.next_sample = sample_steps;
  loop.next_frame = frame_steps;
  loop.started = true;
}

RunResult Simulation::Engine::run(RunObserver* observer) {
  result.time_step_s = dt;
  result.threads = system.config().threads;
  const auto run_start = Clock::now();
  const bool resumed = loop.started;
  if (!resumed) start();
  LoopState& l = loop;
  // A resumed discharge counts its wall time from here, on top of the earlier attempts'.
  Clock::time_point discharge_start = run_start;
  auto wall_s = [&] { return l.earlier_wall_s + seconds_since(run_start); };
  auto discharge_wall_s = [&] {
    return l.earlier_discharge_wall_s + seconds_since(discharge_start);
  };
  auto last_report = Clock::now();
  std::int64_t last_report_particle_steps = l.particle_steps;

  auto finish = [&](RunStatus status, EndReason reason) {
    result.status = status;
    result.end_reason = reason;
    result.wall_s = wall_s();
    result.particle_steps_per_s = l.particle_steps / std::max(result.wall_s, 1e-9);
    if (l.phase == Phase::discharge) {
      result.discharge_wall_s = discharge_wall_s();
      result.discharge_particle_steps_per_s =
          l.discharge_particle_steps / std::max(result.discharge_wall_s, 1e-9);
      result.discharge_steps = system.steps_taken() - l.phase_start_step;
      result.discharge_time_s = static_cast<double>(result.discharge_steps) * dt;
    } else {
      result.fill_steps = system.steps_taken();
      result.fill_time_s = static_cast<double>(result.fill_steps) * dt;
    }
    result.neighbor_rebuilds = system.neighbor_rebuilds();
    result.max_overlap_fraction = system.max_overlap_fraction_seen();
    return result;
  };

  if (observer && frame_steps > 0 && !resumed) observer->on_frame(view(l.phase, 0));
  while (true) {
    const std::int64_t now = system.steps_taken();
    // Every stop of the loop is a state a run can continue from; the first, before any step,
    // has no forces yet and nothing worth keeping.
    if (observer && now > 0 && observer->checkpoint_requested()) {
      observer->on_checkpoint(
          checkpoint(wall_s(), l.phase == Phase::discharge ? discharge_wall_s() : 0));
    }
    std::int64_t target = std::min(l.next_health, l.next_sample);
    const auto live = static_cast<std::int64_t>(system.size());
    system.advance(target - now);
    l.particle_steps += live * (target - now);
    if (l.phase == Phase::discharge) l.discharge_particle_steps += live * (target - now);
    const double phase_time_s = static_cast<double>(target - l.phase_start_step) * dt;

    for (const Exit& e : system.take_exits()) {
      const double t = static_cast<double>(e.step - l.phase_start_step) * dt;
      result.exit_times_s.push_back(t);
      result.exit_masses_kg.push_back(e.mass_kg);
      result.discharged_mass_kg += e.mass_kg;
      l.last_exit_time_s = t;
    }
    result.discharged_particles = static_cast<std::int64_t>(result.exit_times_s.size());

    if (target == l.next_health) {
      l.next_health += health_steps;
      auto issue = system.check_health();
      if (!issue) issue = check_energy();
      if (issue) {
        result.message = "step " + std::to_string(issue->step) + ", particle " +
                         std::to_string(issue->particle_id) + ": " + issue->quantity;
        return finish(RunStatus::diverged, EndReason::diverged);
      }
    }
    // A frame is taken at the first stop at or after it is due, never at a stop of its own: where
    // advance() stops decides when leaving particles are compacted away, which orders the force
    // sums, so a stop added for frames would give the run other bits than a run without them.
    if (frame_steps > 0 && target >= l.next_frame) {
      while (l.next_frame <= target) l.next_frame += frame_steps;
      if (observer) observer->on_frame(view(l.phase, phase_time_s));
    }
    // The discharge's end conditions are checked at every stop of the loop (at most
    // health_check_interval_steps apart), so a mass fraction is not overshot by a whole sample.
    if (l.phase == Phase::discharge) {
      if (const std::optional<RunEnd> end = discharge_end(phase_time_s)) {
        result.samples.push_back({phase_time_s, result.discharged_mass_kg,
                                  static_cast<std::int64_t>(system.size()), system.bridge_count()});
        return finish(end->status, end->reason);
      }
    }
    if (target != l.next_sample) continue;
    l.next_sample += sample_steps;

    const auto left = static_cast<std::int64_t>(system.size());
    const std::int64_t bridges = scene.liquid.wet ? system.bridge_count() : 0;
    result.max_bridges = std::max(result.max_bridges, bridges);
    if (l.phase == Phase::discharge) {
      result.samples.push_back({phase_time_s, result.discharged_mass_kg, left, bridges});
    }
    if (observer) {
      Progress progress;
      progress.phase = l.phase;
      progress.time_s = phase_time_s;
      progress.step = target;
      progress.particles_left = left;
      progress.bridges = bridges;
      progress.discharged_mass_kg = result.discharged_mass_kg;
      progress.filled_mass_kg = result.filled_mass_kg;
      progress.wall_s = wall_s();
      const double interval_s = seconds_since(last_report);
      progress.particle_steps_per_s =
          (l.particle_steps - last_report_particle_steps) / std::max(interval_s, 1e-9);
      last_report = Clock::now();
      last_report_particle_steps = l.particle_steps;
      observer->on_progress(progress);
      if (observer->stop_requested()) return finish(RunStatus::cancelled, EndReason::cancelled);
    }

    if (l.phase == Phase::fill) {
      const double mean_kinetic_j = system.kinetic_energy_j() / static_cast<double>(left);
      const bool settled = phase_time_s >= min_settle_time_s && mean_kinetic_j < settle_energy_j;
      if (!settled && phase_time_s < scene.fill.max_settle_time_s) continue;
      open_gate(settled, target, phase_time_s);
      discharge_start = Clock::now();
      result.samples.push_back({0, 0, left, bridges});
      if (observer && frame_steps > 0) observer->on_frame(view(l.phase, 0));
    }
  }
}

std::optional<Simulation::Engine::RunEnd> Simulation::Engine::discharge_end(
    double phase_time_s) const {
  if (system.size() == 0) return RunEnd{RunStatus::completed, EndReason::empty};
  if (result.discharged_mass_kg >=
      scene.discharge.end_mass_fraction * result.filled_mass_kg * (1 - 1e-12)) {
    return RunEnd{RunStatus::completed, EndReason::mass_fraction};
  }
  if (phase_time_s >= scene.discharge.max_time_s) {
    return RunEnd{RunStatus::completed, EndReason::time_limit};
  }
  if (phase_time_s - loop.last_exit_time_s >= scene.discharge.jam_time_s) {
    return particle_over_outlet() ? RunEnd{RunStatus::jammed, EndReason::jammed}
                                  : RunEnd{RunStatus::completed, EndReason::flow_stopped};
  }
  return std::nullopt;
}

void Simulation::Engine::open_gate(bool settled, std::int64_t step, double fill_time_s) {
  result.settled = settled;
  result.fill_steps = step;
  result.fill_time_s = fill_time_s;
  result.bulk_density_kg_m3 = bulk_density_kg_m3();
  const OverlapStatistics overlaps = system.overlap_statistics();
  result.settled_mean_overlap_fraction = overlaps.mean_fraction;
  result.settled_max_overlap_fraction = overlaps.max_fraction;
  loop.energy_limit_j = kEnergyNoiseAllowance * (system.kinetic_energy_j() +
                                                 system.potential_energy_j(energy_reference_z_m)) +
                        loop.cohesion_allowance_j;
  result.bridges_at_gate_opening = system.bridge_count();
  system.set_segment_wall_enabled(HopperGeometry::kGateWall, false);
  loop.phase = Phase::discharge;
  loop.phase_start_step = step;
  loop.earlier_discharge_wall_s = 0;
}

}  // namespace dem
