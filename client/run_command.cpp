#include "run_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>

#include "dem/memory.hpp"
#include "dem/simulation.hpp"
#include "dem/vtk.hpp"
#include "scene_file.hpp"
#include "text/number_text.hpp"
#include "wire/curve_csv.hpp"
#include "wire/enum_text.hpp"
#include "wire/rpc.hpp"
#include "wire/run_summary.hpp"
#include "wire/steady_rate.hpp"

namespace hopper {
namespace {

std::atomic<bool> interrupted{false};

extern "C" void on_interrupt(int) {
  interrupted = true;
}

// Live progress on stderr: one rewritten line on a terminal, a plain line per second otherwise.
class ConsoleProgress final : public dem::RunObserver {
 public:
  // The solver decides when a frame is due (scene.output.vtk_interval_s); this writes it. The ETA
  // counts to the run's end, `end_mass_fraction` of the filled mass discharged.
  ConsoleProgress(bool show, std::string vtk_dir, double end_mass_fraction)
      : show_(show),
        terminal_(isatty(STDERR_FILENO) == 1),
        frames_(vtk_dir.empty() ? std::nullopt : std::optional<dem::VtkSeries>(vtk_dir)),
        end_fraction_(end_mass_fraction) {}

  // A first line before the solver's first sample, which a large scene reaches only after a while.
  void on_start(const dem::Scene& scene, int threads) const {
    if (!show_) return;
    std::fprintf(stderr,
                 "%s: %lld particles, %d thread%s; filling (a sample every %g s of simulated "
                 "time; ends at %g%% discharged)\n",
                 scene.name.empty() ? "scene" : scene.name.c_str(),
                 static_cast<long long>(scene.particles.count), threads, threads == 1 ? "" : "s",
                 scene.output.sample_interval_s, 100 * end_fraction_);
  }

  void on_progress(const dem::Progress& p) override {
    if (!show_) return;
    if (!terminal_ && p.wall_s - last_plain_line_s_ < 5) return;
    last_plain_line_s_ = p.wall_s;
    const double fraction = p.filled_mass_kg > 0 ? p.discharged_mass_kg / p.filled_mass_kg : 0;
    std::string eta = "-";
    if (p.phase == dem::Phase::discharge && fraction > 0.02) {
      const double discharge_wall = p.wall_s - fill_wall_s_;
      const double left = std::max(0.0, end_fraction_ - fraction);
      eta = std::to_string(static_cast<int>(discharge_wall * left / fraction)) + " s";
    } else if (p.phase == dem::Phase::fill) {
      fill_wall_s_ = p.wall_s;
    }
    std::fprintf(
        stderr,
        "%s%-9s t=%7.3f s  left=%7lld  discharged=%8.5f kg (%5.1f%%)  %.3g particle-steps/s  "
        "ETA %s%s",
        terminal_ ? "\r" : "", dem::to_string(p.phase), p.time_s,
        static_cast<long long>(p.particles_left), p.discharged_mass_kg, 100 * fraction,
        p.particle_steps_per_s, eta.c_str(), terminal_ ? "   " : "\n");
    std::fflush(stderr);
  }

  void on_frame(const dem::ParticleView& view) override {
    if (frames_) frames_->write(view);
  }

  bool stop_requested() override { return interrupted.load(); }

  void end_line() const {
    if (show_ && terminal_) std::fputc('\n', stderr);
  }

 private:
  bool show_;
  bool terminal_;
  std::optional<dem::VtkSeries> frames_;
  double end_fraction_;
  double last_plain_line_s_ = -1e9;
  double fill_wall_s_ = 0;
};

}  // namespace

int run_command(const RunOptions& options) {
  SceneFileResult file = read_scene_file(options.scene_path);
  if (!file.scene) {
    for (const std::string& error : file.errors) std::cerr << "error: " << error << '\n';
    return file.unreadable ? 1 : 2;
  }
  for (const std::string& warning : file.warnings) std::cerr << "warning: " << warning << '\n';
  dem::Scene scene = *file.scene;
  if (const auto available = dem::available_memory_bytes()) {
    if (const auto refusal = dem::memory_refusal(scene, *available)) {
      std::cerr << "error: " << *refusal << '\n';
      return 2;
    }
  }
  for (const std::string& dir : {options.vtk_dir, options.output_dir}) {
    if (dir.empty()) continue;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) {
      std::cerr << "error: cannot create " << dir << ": " << ec.message() << '\n';
      return 1;
    }
  }
  // Frames were asked for on the command line but the scene sets no interval: 50 frames/s.
  if (!options.vtk_dir.empty() && scene.output.vtk_interval_s == 0)
    scene.output.vtk_interval_s = 0.02;

  std::signal(SIGINT, on_interrupt);
  ConsoleProgress progress(!options.quiet, options.vtk_dir, scene.discharge.end_mass_fraction);
  progress.on_start(scene, options.threads);
  dem::RunResult result;
  try {
    dem::Simulation simulation(scene, {.threads = options.threads});
    result = simulation.run(&progress);
  } catch (const std::exception& e) {
    progress.end_line();
    std::cerr << "error: " << e.what() << '\n';
    return 1;
  }
  progress.end_line();
  // The curve goes to discharge.csv with every digit, as `hopper export` writes it.
  hopper::v1::RunSummary summary = wire::run_summary(scene, result, wire::discharge_events(result));
  summary.clear_curve();
  const std::string summary_json = wire::message_json(summary);

  if (!options.output_dir.empty()) {
    std::ofstream(std::filesystem::path(options.output_dir) / "summary.json") << summary_json;
    std::ofstream(std::filesystem::path(options.output_dir) / "discharge.csv")
        << wire::mass_csv(result.samples);
  }
  if (options.json) {
    std::cout << summary_json;
  } else {
    auto number = [](bool known, double value) {
      return known ? text::significant(value, 5) : std::string("n/a");
    };
    std::cout << "scene              " << summary.scene() << '\n'
              << "status             " << wire::enum_text(summary.status()) << " ("
              << wire::enum_text(summary.end_reason()) << ")\n"
              << "particles          " << summary.particles() << '\n'
              << "time step          " << text::significant(summary.dt_s(), 5) << " s, "
              << summary.steps() << " steps (fraction "
              << text::significant(summary.time_step_fraction(), 5) << ", from "
              << (summary.time_step_fraction_from() == "fidelity"
                      ? "fidelity: " + summary.fidelity()
                      : std::string("the scene"))
              << ")\n"
              << "bulk density       "
              << number(summary.bulk_density_kg_m3() > 0, summary.bulk_density_kg_m3())
              << " kg/m^3\n"
              << "discharge rate     "
              << number(summary.has_discharge_rate_kg_s(), summary.discharge_rate_kg_s())
              << " kg/s (standard error "
              << number(summary.has_discharge_rate_standard_error_kg_s(),
                        summary.discharge_rate_standard_error_kg_s())
              << " kg/s)\n"
              << "discharged         " << text::significant(summary.discharged_mass_kg(), 5)
              << " kg of " << text::significant(summary.filled_mass_kg(), 5) << " kg in "
              << text::significant(summary.discharge_time_s(), 5) << " s\n"
              << "overlap / d        settled mean "
              << text::significant(summary.settled_mean_overlap_fraction(), 5) << ", settled max "
              << text::significant(summary.settled_max_overlap_fraction(), 5) << ", largest in run "
              << text::significant(summary.max_overlap_fraction(), 5) << '\n'
              << "wall time          " << text::significant(summary.wall_s(), 5) << " s, "
              << text::significant(summary.particle_steps_per_s(), 5)
              << " particle-steps/s (discharge "
              << text::significant(summary.discharge_particle_steps_per_s(), 5) << ")\n";
    if (!summary.message().empty()) std::cout << "message            " << summary.message() << '\n';
  }
  switch (result.status) {
    case dem::RunStatus::completed:
    case dem::RunStatus::jammed:
      return 0;
    case dem::RunStatus::diverged:
      std::cerr << "error: diverged: " << result.message << '\n';
      return 3;
    case dem::RunStatus::cancelled:
      return 130;
  }
  return 1;
}

}  // namespace hopper
