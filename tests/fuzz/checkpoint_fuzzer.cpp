// libFuzzer target: a checkpoint as Simulation::restore reads it (a worker's bytes, stored by the
// server, fetched by the next attempt). The input is the state; the target puts in front of it the
// header a checkpoint of the scene would have, its checksum included, so that mutations reach the
// state's reader instead of stopping at the checksum. The input is also tried alone, for the
// header's reader.
//
// Properties, beyond "no crash, leak, hang or undefined behaviour", which also hold for the
// solver running from any state the reader accepts:
// - what the solver writes from an accepted state, the reader accepts again.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "checkpoint_header.hpp"
#include "checkpoint_scene.hpp"
#include "dem/simulation.hpp"
#include "fuzz_check.hpp"

namespace {

// Takes a checkpoint at the first stop of the run's loop and stops at its first sample.
struct CheckpointOnce final : dem::RunObserver {
  std::optional<dem::Checkpoint> taken;
  bool sampled = false;
  bool checkpoint_requested() override { return !taken; }
  void on_checkpoint(dem::Checkpoint c) override { taken = std::move(c); }
  void on_progress(const dem::Progress&) override { sampled = true; }
  bool stop_requested() override { return sampled; }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const dem::Scene scene = fuzz::checkpoint_scene();
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  dem::Simulation(scene).restore(input);

  const std::string checkpoint = dem::checkpoint_header(scene, 1, input) + std::string(input);
  dem::Simulation simulation(scene);
  if (simulation.restore(checkpoint)) return 0;
  CheckpointOnce observer;
  simulation.run(&observer);
  if (observer.taken) {
    const auto refusal = dem::Simulation(scene).restore(observer.taken->bytes);
    if (refusal) std::fprintf(stderr, "refused its own checkpoint: %s\n", refusal->c_str());
    FUZZ_CHECK(!refusal);
  }
  return 0;
}
