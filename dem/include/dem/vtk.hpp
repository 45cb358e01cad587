// A run's frames as a ParaView series (docs/paraview.md). Each frame is three VTK XML PolyData
// files (.vtp, raw binary appended data): the particles as vertices (radius, id, velocity, angular
// velocity, contact count), the liquid bridges of a wet scene as lines (their capillary force),
// and the walls and outlet as quads (their kind). One .pvd per phase, fill.pvd and discharge.pvd,
// lists the frames with their simulated times since the phase began; it is rewritten after every
// frame, so a run stopped anywhere leaves a series ParaView opens.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "dem/simulation.hpp"

namespace dem {

// The walls file's cell array "kind".
enum class SurfaceKind : int { wall = 0, gate = 1, outlet = 2 };

class VtkSeries {
 public:
  // The directory must exist.
  explicit VtkSeries(std::filesystem::path directory);

  // Writes one frame and rewrites its phase's .pvd; throws std::runtime_error naming the path
  // when a file cannot be written.
  void write(const ParticleView& frame);

 private:
  struct Entry {
    double time_s;
    std::vector<std::pair<std::string, std::string>> parts;  // name, file
  };
  void write_collection(Phase phase, const std::vector<Entry>& entries) const;

  std::filesystem::path directory_;
  int frames_ = 0;
  std::vector<Entry> fill_, discharge_;
};

}  // namespace dem
