#include "dem/vtk.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <span>
#include <stdexcept>

#include "text/number_text.hpp"

namespace dem {
namespace {

const char* byte_order() {
  return std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian";
}

template <class T>
constexpr const char* vtk_type() {
  if constexpr (std::is_same_v<T, double>) return "Float64";
  if constexpr (std::is_same_v<T, float>) return "Float32";
  if constexpr (std::is_same_v<T, std::int64_t>) return "Int64";
  if constexpr (std::is_same_v<T, std::int32_t>) return "Int32";
  if constexpr (std::is_same_v<T, std::uint8_t>) return "UInt8";
}

struct DataArray {
  std::string name;
  const char* type;
  int components;
  std::string bytes;
};

template <class T>
DataArray data_array(std::string name, int components, std::span<const T> values) {
  return {std::move(name), vtk_type<T>(), components,
          std::string(reinterpret_cast<const char*>(values.data()), values.size_bytes())};
}

// Interleaves the columns a, b, c into (a0, b0, c0, a1, ...), as T.
template <class T>
std::vector<T> interleave(std::span<const double> a, std::span<const double> b,
                          std::span<const double> c) {
  std::vector<T> out;
  out.reserve(3 * a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    out.insert(out.end(), {static_cast<T>(a[i]), static_cast<T>(b[i]), static_cast<T>(c[i])});
  }
  return out;
}

// One PolyData piece with cells of a single kind ("Verts", "Lines" or "Polys").
struct PolyData {
  std::vector<double> points;  // x, y, z per point, m
  const char* cell_kind = "Verts";
  std::vector<std::int32_t> connectivity, offsets;
  std::vector<DataArray> point_data, cell_data;
};

// VTK's XML format with raw appended data: each array is a UInt64 byte count and its bytes, at
// the offset its DataArray element names, after the '_' that opens the appended section.
void write_vtp(const std::filesystem::path& path, const PolyData& data, double time_s) {
  std::string blob, xml;
  auto array_element = [&blob](const DataArray& a, const std::string& extra = "") {
    std::string element = "<DataArray type=\"" + std::string(a.type) + "\" Name=\"" + a.name +
                          "\" NumberOfComponents=\"" + std::to_string(a.components) + "\"" + extra +
                          " format=\"appended\" offset=\"" + std::to_string(blob.size()) + "\"/>\n";
    const std::uint64_t size = a.bytes.size();
    blob.append(reinterpret_cast<const char*>(&size), sizeof size);
    blob += a.bytes;
    return element;
  };
  const std::size_t points = data.points.size() / 3;
  const std::size_t cells = data.offsets.size();
  const double time[] = {time_s};
  xml += std::string("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" ") +
         "byte_order=\"" + byte_order() + "\" header_type=\"UInt64\">\n<PolyData>\n<FieldData>\n";
  xml += array_element(data_array<double>("TimeValue", 1, time), " NumberOfTuples=\"1\"");
  xml += "</FieldData>\n<Piece NumberOfPoints=\"" + std::to_string(points) + "\"";
  for (const char* kind : {"Verts", "Lines", "Strips", "Polys"}) {
    xml += std::string(" NumberOf") + kind + "=\"" +
           std::to_string(std::string_view(kind) == data.cell_kind ? cells : 0) + "\"";
  }
  xml += ">\n<PointData>\n";
  for (const DataArray& a : data.point_data) xml += array_element(a);
  xml += "</PointData>\n<CellData>\n";
  for (const DataArray& a : data.cell_data) xml += array_element(a);
  xml += "</CellData>\n<Points>\n";
  xml += array_element(data_array<double>("Points", 3, data.points));
  xml += std::string("</Points>\n<") + data.cell_kind + ">\n";
  xml += array_element(data_array<std::int32_t>("connectivity", 1, data.connectivity));
  xml += array_element(data_array<std::int32_t>("offsets", 1, data.offsets));
  xml += std::string("</") + data.cell_kind + ">\n</Piece>\n</PolyData>\n";
  xml += "<AppendedData encoding=\"raw\">\n_";

  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out << xml << blob << "\n</AppendedData>\n</VTKFile>\n";
  if (!out) throw std::runtime_error("error while writing " + path.string());
}

PolyData particles(const ParticleView& frame, const ContactSnapshot& contacts) {
  const ParticleSystem& s = frame.system;
  PolyData data;
  data.points = interleave<double>(s.x(), s.y(), s.z());
  for (std::size_t i = 0; i < s.size(); ++i) {
    data.connectivity.push_back(static_cast<std::int32_t>(i));
    data.offsets.push_back(static_cast<std::int32_t>(i + 1));
  }
  // Positions and radii keep every bit (contacts can be recomputed from them); the velocities are
  // for seeing, and single precision's seven digits halve their share of the file.
  const std::vector<float> velocity = interleave<float>(s.vx(), s.vy(), s.vz());
  const std::vector<float> spin = interleave<float>(s.wx(), s.wy(), s.wz());
  std::vector<std::uint8_t> contact_count(contacts.contacts.size());
  for (std::size_t i = 0; i < contact_count.size(); ++i) {
    contact_count[i] = static_cast<std::uint8_t>(std::min(contacts.contacts[i], 255));
  }
  data.point_data.push_back(data_array("radius_m", 1, s.radius()));
  data.point_data.push_back(data_array("id", 1, s.ids()));
  data.point_data.push_back(data_array<float>("velocity_m_s", 3, velocity));
  data.point_data.push_back(data_array<float>("angular_velocity_rad_s", 3, spin));
  data.point_data.push_back(data_array<std::uint8_t>("contacts", 1, contact_count));
  return data;
}

PolyData bridges(const ParticleView& frame, const ContactSnapshot& contacts) {
  const ParticleSystem& s = frame.system;
  PolyData data;
  data.cell_kind = "Lines";
  std::vector<double> force;
  std::vector<std::int64_t> particle_id, other_id;
  for (const ContactSnapshot::Bridge& b : contacts.bridges) {
    const auto i = static_cast<std::size_t>(b.particle);
    data.points.insert(data.points.end(), {s.x()[i], s.y()[i], s.z()[i], b.other_end_m.x,
                                           b.other_end_m.y, b.other_end_m.z});
    data.connectivity.push_back(static_cast<std::int32_t>(data.connectivity.size()));
    data.connectivity.push_back(static_cast<std::int32_t>(data.connectivity.size()));
    data.offsets.push_back(static_cast<std::int32_t>(data.connectivity.size()));
    force.push_back(b.capillary_force_n);
    particle_id.push_back(s.ids()[i]);
    other_id.push_back(b.other_particle < 0 ? -1
                                            : s.ids()[static_cast<std::size_t>(b.other_particle)]);
  }
  data.cell_data.push_back(data_array<double>("capillary_force_n", 1, force));
  data.cell_data.push_back(data_array<std::int64_t>("particle_id", 1, particle_id));
  data.cell_data.push_back(data_array<std::int64_t>("other_particle_id", 1, other_id));
  return data;
}

// Each segment wall extruded over the thickness, and the slot: the gate while it is closed, the
// outlet once it is open.
PolyData walls(const ParticleView& frame) {
  const ParticleSystem& s = frame.system;
  const std::vector<SegmentWall>& segments = s.config().segment_walls;
  PolyData data;
  data.cell_kind = "Polys";
  std::vector<std::int32_t> kind;
  auto quad = [&](const SegmentWall& w, SurfaceKind k) {
    const auto first = static_cast<std::int32_t>(data.points.size() / 3);
    data.points.insert(data.points.end(),
                       {w.x0_m, 0, w.z0_m, w.x1_m, 0, w.z1_m, w.x1_m, frame.thickness_m, w.z1_m,
                        w.x0_m, frame.thickness_m, w.z0_m});
    for (std::int32_t c = 0; c < 4; ++c) data.connectivity.push_back(first + c);
    data.offsets.push_back(static_cast<std::int32_t>(data.connectivity.size()));
    kind.push_back(static_cast<std::int32_t>(k));
  };
  for (std::size_t w = 0; w < segments.size(); ++w) {
    if (w != frame.gate_wall && s.segment_wall_enabled(w)) quad(segments[w], SurfaceKind::wall);
  }
  // The slot is where the gate stands, open or closed.
  quad(segments[frame.gate_wall],
       s.segment_wall_enabled(frame.gate_wall) ? SurfaceKind::gate : SurfaceKind::outlet);
  data.cell_data.push_back(data_array<std::int32_t>("kind", 1, kind));
  return data;
}

void write_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path partial = path.string() + ".partial";
  {
    std::ofstream out(partial);
    out << text;
    if (!out) throw std::runtime_error("error while writing " + partial.string());
  }
  std::filesystem::rename(partial, path);
}

}  // namespace

VtkSeries::VtkSeries(std::filesystem::path directory) : directory_(std::move(directory)) {}

void VtkSeries::write(const ParticleView& frame) {
  const ContactSnapshot contacts = frame.system.contact_snapshot();
  char stem[64];
  std::snprintf(stem, sizeof stem, "%s_%05d", to_string(frame.phase), frames_++);
  Entry entry{frame.time_s, {}};
  auto part = [&](const char* name, const PolyData& data) {
    const std::string file = std::string(stem) + "_" + name + ".vtp";
    write_vtp(directory_ / file, data, frame.time_s);
    entry.parts.emplace_back(name, file);
  };
  part("particles", particles(frame, contacts));
  if (frame.system.config().liquid.wet()) part("bridges", bridges(frame, contacts));
  part("walls", walls(frame));
  std::vector<Entry>& entries = frame.phase == Phase::fill ? fill_ : discharge_;
  entries.push_back(std::move(entry));
  write_collection(frame.phase, entries);
}

void VtkSeries::write_collection(Phase phase, const std::vector<Entry>& entries) const {
  std::string xml = std::string("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" ") +
                    "version=\"1.0\" byte_order=\"" + byte_order() + "\">\n<Collection>\n";
  for (const Entry& e : entries) {
    for (std::size_t p = 0; p < e.parts.size(); ++p) {
      xml += "<DataSet timestep=\"" + text::shortest(e.time_s) + "\" part=\"" + std::to_string(p) +
             "\" name=\"" + e.parts[p].first + "\" file=\"" + e.parts[p].second + "\"/>\n";
    }
  }
  xml += "</Collection>\n</VTKFile>\n";
  write_atomically(directory_ / (std::string(to_string(phase)) + ".pvd"), xml);
}

}  // namespace dem
