// Runs one hopper scene: fill, settle, open the gate, discharge (docs/physics.md, Hopper, fill and
// discharge).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dem/scene.hpp"
#include "dem/system.hpp"
#include "dem/version.hpp"

namespace dem {

enum class Phase { fill, discharge };
enum class RunStatus { completed, jammed, diverged, cancelled };
// Why a run that did not diverge ended.
enum class EndReason {
  empty,
  mass_fraction,
  time_limit,
  flow_stopped,
  jammed,
  diverged,
  cancelled
};

const char* to_string(Phase phase);
const char* to_string(RunStatus status);
const char* to_string(EndReason reason);

struct Progress {
  Phase phase = Phase::fill;
  double time_s = 0;      // simulated time since the start of the phase
  std::int64_t step = 0;  // steps since the start of the run
  std::int64_t particles_left = 0;
  std::int64_t bridges = 0;
  double discharged_mass_kg = 0;
  double filled_mass_kg = 0;
  double particle_steps_per_s = 0;  // measured over the last report interval
  double wall_s = 0;
};

// A frame of a run, for output (vtk.hpp): the live particles, their contacts and the walls as they
// stand, read-only.
struct ParticleView {
  Phase phase;
  double time_s;  // since the start of the phase, s
  const ParticleSystem& system;
  // The segment wall that spans the outlet, from its left lip to its right: it closes the outlet
  // during the fill and is disabled when the gate opens.
  std::size_t gate_wall;
  double thickness_m;  // the hopper's extent along y, m
};

// A run's whole state at a stop of its loop: the particles, the contact and bridge histories, the
// neighbour list, the discharge record so far and the loop's counters. The fill's placement is
// deterministic and nothing after it draws a random number, so there is no random state to keep.
// Simulation::restore continues a run from it to the bit.
struct Checkpoint {
  Phase phase = Phase::fill;
  double time_s = 0;      // simulated time since the start of the phase, s
  std::int64_t step = 0;  // steps since the start of the run
  // Self-describing and checksummed: the format, the solver version, the scene and the thread
  // count that wrote it, then the state.
  std::string bytes;
};

// Observer of a run. Called on the solver's thread at each output sample interval; never per
// step or per pair.
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void on_progress(const Progress&) {}
  virtual void on_frame(const ParticleView&) {}
  // Polled at each sample interval; returning true ends the run as cancelled.
  virtual bool stop_requested() { return false; }
  // Polled at every stop of the run's loop (at most numerics.health_check_interval_steps apart):
  // returning true has the run hand on_checkpoint its state there, then go on.
  virtual bool checkpoint_requested() { return false; }
  virtual void on_checkpoint(Checkpoint) {}
};

struct MassSample {
  double time_s;  // since the gate opened
  double discharged_mass_kg;
  std::int64_t particles_left;
  std::int64_t bridges;  // live liquid bridges, particle-particle and particle-wall
};

struct RunResult {
  RunStatus status = RunStatus::completed;
  EndReason end_reason = EndReason::empty;
  std::string message;  // for diverged: the step, the particle and the quantity

  std::int64_t particles = 0;
  double time_step_s = 0;
  std::int64_t fill_steps = 0;
  std::int64_t discharge_steps = 0;
  std::int64_t neighbor_rebuilds = 0;
  int threads = 1;  // solver threads the run used: its bits depend on the count
  double wall_s = 0;
  double discharge_wall_s = 0;
  // Particle-steps per wall second over the whole run and over the discharge alone.
  double particle_steps_per_s = 0;
  double discharge_particle_steps_per_s = 0;

  double fill_time_s = 0;  // simulated settling time
  bool settled = false;    // kinetic-energy threshold reached (else the fill hit its time limit)
  double filled_mass_kg = 0;
  // Bulk density in the bin before the gate opened, away from the walls; 0 if the bed is too
  // shallow to measure.
  double bulk_density_kg_m3 = 0;
  // Overlaps of the settled bed as fractions of the smaller diameter of each pair.
  double settled_mean_overlap_fraction = 0;
  double settled_max_overlap_fraction = 0;
  // Largest overlap seen at any step of the run, fraction of the smallest diameter.
  double max_overlap_fraction = 0;

  // Live liquid bridges (0 in a dry scene): when the gate opened, and the most at any sample.
  std::int64_t bridges_at_gate_opening = 0;
  std::int64_t max_bridges = 0;

  double discharge_time_s = 0;
  double discharged_mass_kg = 0;
  std::int64_t discharged_particles = 0;
  // Each discharged particle: when it left (s since the gate opened) and its mass (kg).
  std::vector<double> exit_times_s;
  std::vector<double> exit_masses_kg;
  std::vector<MassSample> samples;
};

// How the solver runs, not what it computes: none of these changes a result.
struct SolverOptions {
  VectorWidth vector_width = VectorWidth::best;
  int threads = 1;  // see SystemConfig::threads: the bits depend on the count, the physics not
};

class Simulation {
 public:
  explicit Simulation(const Scene& scene, SolverOptions options = {});
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  RunResult run(RunObserver* observer = nullptr);
  // Has run() continue from a checkpoint written by a run of the same scene, solver version and
  // thread count. Returns why it refuses one (not a checkpoint, another format, solver, scene or
  // thread count, corrupt), leaving the simulation as it was; the result of the continued run is
  // the uninterrupted run's to the bit, its wall times the sum of the attempts'.
  std::optional<std::string> restore(std::string_view checkpoint);

 private:
  struct Engine;
  std::unique_ptr<Engine> engine_;
};

}  // namespace dem
