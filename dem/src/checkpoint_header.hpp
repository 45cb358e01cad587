// The header in front of a checkpoint's state (dem/simulation.hpp): whose state follows (the
// format, the byte order, the solver version, the scene, the thread count) and the state's
// checksum, so that a reader refuses what it cannot continue before it reads a value.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "dem/scene.hpp"

namespace dem {

std::string checkpoint_header(const Scene& scene, int threads, std::string_view state);

struct CheckedCheckpoint {
  std::string_view state;              // what follows the header, when it is accepted
  std::optional<std::string> refusal;  // why not
};
// Reads the header at the front of `bytes` for a run of `scene` on `threads` threads.
CheckedCheckpoint check_checkpoint_header(std::string_view bytes, const Scene& scene, int threads);

}  // namespace dem
