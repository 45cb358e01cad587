// What a checkpoint costs (docs/service.md, "Checkpoints"): its size, the solver's time to write
// it and a fresh simulation's time to restore it, at a point of a scene's discharge, beside the
// time of one solver step there. Usage:
//   bench_checkpoint_cost SCENE.yaml [--at-fraction F] [--threads N]
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <optional>

#include "dem/simulation.hpp"
#include "scene_file.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Asks for one checkpoint once the discharge has passed the fraction, times its writing, stops.
struct OneCheckpoint final : dem::RunObserver {
  double at_fraction = 0.2;
  dem::Progress latest;
  std::optional<dem::Checkpoint> taken;
  Clock::time_point asked;
  double write_ms = 0;
  double particle_steps_per_s = 0;

  void on_progress(const dem::Progress& p) override {
    latest = p;
    if (p.phase == dem::Phase::discharge) particle_steps_per_s = p.particle_steps_per_s;
  }
  bool checkpoint_requested() override {
    const bool due = !taken && latest.phase == dem::Phase::discharge &&
                     latest.discharged_mass_kg >= at_fraction * latest.filled_mass_kg;
    if (due) asked = Clock::now();
    return due;
  }
  void on_checkpoint(dem::Checkpoint c) override {
    write_ms = ms_since(asked);
    taken = std::move(c);
  }
  bool stop_requested() override { return taken.has_value(); }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_checkpoint_cost: a checkpoint's size, write and restore time mid-discharge"};
  std::string path;
  OneCheckpoint observer;
  int threads = 1;
  app.add_option("scene", path, "Scene file")->required()->check(CLI::ExistingFile);
  app.add_option("--at-fraction", observer.at_fraction, "discharged mass fraction to stop at")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();
  app.add_option("--threads", threads, "solver threads")->check(CLI::Range(1, 256));
  CLI11_PARSE(app, argc, argv);
  const auto file = hopper::read_scene_file(path);
  if (!file.scene) {
    for (const auto& e : file.errors) std::fprintf(stderr, "%s\n", e.c_str());
    return 2;
  }
  dem::Simulation(*file.scene, {.threads = threads}).run(&observer);
  if (!observer.taken) {
    std::fprintf(stderr, "the run ended before the fraction\n");
    return 1;
  }
  const dem::Checkpoint& c = *observer.taken;
  dem::Simulation fresh(*file.scene, {.threads = threads});
  const auto restore_start = Clock::now();
  const auto refusal = fresh.restore(c.bytes);
  const double restore_ms = ms_since(restore_start);
  if (refusal) {
    std::fprintf(stderr, "refused: %s\n", refusal->c_str());
    return 1;
  }
  const double particles = static_cast<double>(observer.latest.particles_left);
  const double step_ms = 1e3 * particles / observer.particle_steps_per_s;
  std::printf(
      "scene %s, %s t = %.4g s, %.0f particles left\n"
      "checkpoint %zu bytes (%.0f bytes a particle)\n"
      "write %.2f ms, restore %.2f ms; one step %.3f ms (write = %.1f steps)\n",
      file.scene->name.c_str(), dem::to_string(c.phase), c.time_s, particles, c.bytes.size(),
      static_cast<double>(c.bytes.size()) / particles, observer.write_ms, restore_ms, step_ms,
      observer.write_ms / step_ms);
  return 0;
}
