// A scene's content key: equal resolved scenes, equal hashes.
#pragma once

#include <string>
#include <string_view>

#include "dem/scene.hpp"

namespace wire {

// Lower-case hex SHA-256 of the bytes: 64 characters.
std::string sha256_hex(std::string_view bytes);

// sha256_hex(dem::canonical_scene_text(scene)).
std::string scene_hash(const dem::Scene& scene);

}  // namespace wire
