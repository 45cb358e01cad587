// Writes the seeds of the binary fuzz targets: each scene file of a folder as the Scene message
// and each sweep file as the SweepSpec message that `hopper submit` would send, and the states of
// checkpoints of the checkpoint target's scene, in its fill and in its discharge.
// Usage: fuzz_seed_writer SCENES_DIR OUT_DIR (writes OUT_DIR/scene/*.pb, OUT_DIR/sweep/*.pb and
// OUT_DIR/checkpoint/*.state).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "checkpoint_header.hpp"
#include "checkpoint_scene.hpp"
#include "dem/simulation.hpp"
#include "scene_file.hpp"
#include "sweep_file.hpp"
#include "wire/scene_codec.hpp"

namespace {

// Checkpoints of the scene at a few stops of its run, in the fill and in the discharge.
struct CheckpointEvery final : dem::RunObserver {
  std::vector<dem::Checkpoint> taken;
  int stops = 0;
  bool checkpoint_requested() override { return ++stops % 40 == 0 && taken.size() < 6; }
  void on_checkpoint(dem::Checkpoint c) override { taken.push_back(std::move(c)); }
};

int write_checkpoint_states(const std::filesystem::path& out) {
  const dem::Scene scene = fuzz::checkpoint_scene();
  CheckpointEvery observer;
  dem::Simulation(scene).run(&observer);
  const std::size_t header = dem::checkpoint_header(scene, 1, "").size();
  int written = 0;
  for (std::size_t k = 0; k < observer.taken.size(); ++k) {
    std::ofstream state(out / ("state-" + std::to_string(k) + ".state"), std::ios::binary);
    state << observer.taken[k].bytes.substr(header);
    written += state.good();
  }
  return written;
}

bool write_message(const google::protobuf::Message& message, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  return message.SerializeToOstream(&out) && out.good();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: fuzz_seed_writer SCENES_DIR OUT_DIR\n";
    return 64;
  }
  namespace fs = std::filesystem;
  const fs::path scenes = argv[1], out = argv[2];
  fs::create_directories(out / "scene");
  fs::create_directories(out / "sweep");
  fs::create_directories(out / "checkpoint");
  if (write_checkpoint_states(out / "checkpoint") == 0) {
    std::cerr << "fuzz_seed_writer: no checkpoint state written\n";
    return 1;
  }
  int written = 0;
  for (const auto& entry : fs::directory_iterator(scenes)) {
    const fs::path& path = entry.path();
    const std::string name = path.filename().string();
    if (path.extension() != ".yaml") continue;
    if (name.ends_with(".sweep.yaml")) {
      const hopper::SweepFileResult sweep = hopper::read_sweep_file(path);
      if (!sweep.spec) continue;
      written += write_message(*sweep.spec, out / "sweep" / (name + ".pb"));
      continue;
    }
    const auto text = hopper::read_text_file(path);
    if (!text) continue;
    hopper::v1::Scene message;
    if (!wire::scene_from_keys(hopper::read_scene_keys(*text, name).keys, message).empty())
      continue;
    written += write_message(message, out / "scene" / (name + ".pb"));
  }
  if (written == 0) {
    std::cerr << "fuzz_seed_writer: no seed written from " << scenes << "\n";
    return 1;
  }
  return 0;
}
