// A scene's content key: equal resolved scenes, equal hashes.
#pragma once

#include <string>

#include "dem/scene.hpp"

namespace wire {

// Lower-case hex SHA-256 of dem::canonical_scene_text(scene): 64 characters.
std::string scene_hash(const dem::Scene& scene);

}  // namespace wire
