#include "wire/scene_hash.hpp"

namespace wire {

std::string scene_hash(const dem::Scene& scene) {
  return sha256_hex(dem::canonical_scene_text(scene));
}

std::string run_hash(const dem::Scene& scene) {
  dem::Scene run = scene;
  run.discharge.steady_window_start = 0;
  run.discharge.steady_window_end = 1;
  // The prefix keeps the two key spaces apart: no run hash equals a scene hash.
  return sha256_hex("run\n" + dem::canonical_scene_text(run));
}

}  // namespace wire
