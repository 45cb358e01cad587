// A scene's content key: equal resolved scenes, equal hashes.
#pragma once

#include <string>

#include "dem/scene.hpp"
#include "wire/rpc.hpp"

namespace wire {

// sha256_hex(dem::canonical_scene_text(scene)).
std::string scene_hash(const dem::Scene& scene);

// The key of the run the solver computes for the scene: the scene hash without the steady window,
// which only the reading of the rate uses (wire/steady_rate.hpp), never the solver. Scenes that
// differ only in their window share it, so the server reads one run for all of them.
std::string run_hash(const dem::Scene& scene);

}  // namespace wire
