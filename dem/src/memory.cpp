#include "dem/memory.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace dem {
namespace {
// Centres within a distance c of a particle in a packing of solid fraction phi, for diameter d:
// 8 phi (c / d)^3; random close packing is at most phi = 0.64, the densest packing 0.74.
constexpr double kDensestSolidFraction = 0.74;
// A listed pair: neighbour index (4), periodic image (1), tangential spring (24), bridge flag (1).
constexpr double kBytesPerPair = 30;
// Two lists (current and previous) whose vectors may hold twice what they use after growing.
constexpr double kListCopies = 4;
// ParticleStore's 25 eight-byte numbers, the cell grid's three per-particle indices, the fill's
// placement (32) and the exit record (16).
constexpr double kBytesPerParticle = 25 * 8 + 3 * 4 + 32 + 16;
// A wall slot per particle: tangential spring (24), bridge flag (1), listed wall (1), offset (4).
constexpr double kBytesPerWallSlot = 30;

std::string gibibytes(double bytes) {
  std::ostringstream text;
  text.precision(3);
  text << bytes / (1024.0 * 1024 * 1024) << " GiB";
  return text.str();
}
}  // namespace

std::int64_t run_memory_bytes(const Scene& scene) {
  const double d_min = scene.particles.diameter_m * (1 - scene.particles.diameter_spread);
  const double d_max = scene.particles.diameter_m * (1 + scene.particles.diameter_spread);
  const double reach_m = d_max + scene.numerics.neighbor_skin_m + bridge_rupture_distance_m(scene);
  const double pairs_per_particle = 0.5 * 8 * kDensestSolidFraction * std::pow(reach_m / d_min, 3);
  const double walls =
      5 + (scene.hopper.thickness_boundary == ThicknessBoundary::walls ? 2.0 : 0.0);
  const auto n = static_cast<double>(scene.particles.count);
  const double per_particle_bytes = kBytesPerParticle + walls * kBytesPerWallSlot +
                                    kListCopies * pairs_per_particle * kBytesPerPair;
  const double grid_bytes = 4 * grid_cells_of_one_diameter(scene);
  return static_cast<std::int64_t>(std::ceil(n * per_particle_bytes + grid_bytes));
}

std::optional<std::int64_t> available_memory_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  std::int64_t kib = 0;
  std::string unit;
  while (meminfo >> key >> kib >> unit) {
    if (key == "MemAvailable:") return kib * 1024;
  }
  return std::nullopt;
}

std::optional<std::string> memory_refusal(const Scene& scene, std::int64_t available_bytes) {
  const std::int64_t needed = run_memory_bytes(scene);
  if (needed <= available_bytes) return std::nullopt;
  return "particles.count = " + std::to_string(scene.particles.count) + " needs about " +
         gibibytes(static_cast<double>(needed)) + " of memory and this machine has " +
         gibibytes(static_cast<double>(available_bytes)) + " available";
}

}  // namespace dem
