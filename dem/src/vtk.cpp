#include "dem/vtk.hpp"

#include <fstream>
#include <stdexcept>

namespace dem {

void write_vtk_frame(const std::filesystem::path& path, const ParticleView& v) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out.precision(9);
  const std::size_t n = v.x.size();
  out << "# vtk DataFile Version 3.0\nhopper " << to_string(v.phase) << " t=" << v.time_s
      << " s\nASCII\nDATASET POLYDATA\nPOINTS " << n << " double\n";
  for (std::size_t i = 0; i < n; ++i) out << v.x[i] << ' ' << v.y[i] << ' ' << v.z[i] << '\n';
  out << "VERTICES " << n << ' ' << 2 * n << '\n';
  for (std::size_t i = 0; i < n; ++i) out << "1 " << i << '\n';
  out << "POINT_DATA " << n << "\nSCALARS radius_m double 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < n; ++i) out << v.radius[i] << '\n';
  out << "SCALARS id int 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < n; ++i) out << v.id[i] << '\n';
  out << "VECTORS velocity_m_s double\n";
  for (std::size_t i = 0; i < n; ++i) out << v.vx[i] << ' ' << v.vy[i] << ' ' << v.vz[i] << '\n';
  if (!out) throw std::runtime_error("error while writing " + path.string());
}

}  // namespace dem
