// Legacy VTK polydata frames of the particles (ParaView and VisIt open them; glyph by "radius").
#pragma once

#include <filesystem>

#include "dem/simulation.hpp"

namespace dem {

// Writes one frame; throws std::runtime_error naming the path when it cannot be written.
void write_vtk_frame(const std::filesystem::path& path, const ParticleView& view);

}  // namespace dem
