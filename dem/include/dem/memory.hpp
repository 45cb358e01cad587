// What a run needs in memory, and what this machine has: a scene too large for the machine is
// refused before it starts, with both figures (docs/stability.md), rather than failing mid-run.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "dem/scene.hpp"

namespace dem {

// An upper estimate of the solver's memory for the scene, bytes: per particle its state
// (ParticleStore: 25 numbers and a tangential spring per wall), two Verlet lists (the current
// and the previous one, with room to grow), the fill and the exit record; plus the cell grid.
std::int64_t run_memory_bytes(const Scene& scene);

// MemAvailable of /proc/meminfo, bytes; nullopt where the kernel does not say.
std::optional<std::int64_t> available_memory_bytes();

// Why the scene cannot run within available_bytes ("needs 3.1 GiB, 2.0 GiB available"), or
// nullopt when it fits.
std::optional<std::string> memory_refusal(const Scene& scene, std::int64_t available_bytes);

}  // namespace dem
