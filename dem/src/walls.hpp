// Static analytic walls: segments in the xz-plane extruded along y, and planes y = const.
#pragma once

#include <cmath>
#include <vector>

#include "dem/system.hpp"

namespace dem {

struct WallContactPoint {
  Vec3 normal;  // unit, from the wall to the particle centre
  double distance_m;
  // The closest point is on the face and the centre behind it: the floor's underside. Contact
  // acts there (nothing passes through a wall), a liquid bridge does not (docs/stability.md,
  // findings 5 and 6).
  bool back_face = false;
  // The curvature of the edge the closest point is at, 1/m (SegmentWall); 0 on a face.
  double edge_curvature_1_m = 0;
};

struct Segment {
  double x0, z0;              // start, m
  double dx, dz;              // end minus start, m
  double inv_length2;         // 1/m^2
  double normal_x, normal_z;  // unit normal towards the particles' side (left of start -> end)
  double start_edge_curvature_1_m, end_edge_curvature_1_m;

  explicit Segment(const SegmentWall& w)
      : x0(w.x0_m),
        z0(w.z0_m),
        dx(w.x1_m - w.x0_m),
        dz(w.z1_m - w.z0_m),
        start_edge_curvature_1_m(w.start_edge_curvature_1_m),
        end_edge_curvature_1_m(w.end_edge_curvature_1_m) {
    const double length2 = dx * dx + dz * dz;
    inv_length2 = 1 / length2;
    const double inv_length = 1 / std::sqrt(length2);
    normal_x = -dz * inv_length;
    normal_z = dx * inv_length;
  }

  // Closest point of the segment (its face, or an end as an edge) to a centre (x, z), and
  // whether that point is on the face seen from behind.
  WallContactPoint closest(double x, double z) const {
    const double px = x - x0, pz = z - z0;
    const double t = (px * dx + pz * dz) * inv_length2;
    const bool on_face = t > 0 && t < 1;  // an end is an edge, from either side
    const double clamped = t < 0 ? 0 : (t > 1 ? 1 : t);
    const double cx = px - clamped * dx, cz = pz - clamped * dz;
    const double distance2 = cx * cx + cz * cz;
    const bool back_face = on_face && px * normal_x + pz * normal_z < 0;
    const double edge_curvature =
        on_face ? 0 : (clamped == 0 ? start_edge_curvature_1_m : end_edge_curvature_1_m);
    if (distance2 == 0) return {{normal_x, 0, normal_z}, 0, false, edge_curvature};
    const double distance = std::sqrt(distance2);
    return {{cx / distance, 0, cz / distance}, distance, back_face, edge_curvature};
  }
};

struct Walls {
  std::vector<Segment> segments;
  std::vector<PlaneWallY> planes;
  std::vector<bool> segment_enabled;

  explicit Walls(const SystemConfig& config) {
    for (const auto& w : config.segment_walls) segments.emplace_back(w);
    planes = config.plane_walls;
    segment_enabled.assign(segments.size(), true);
  }

  std::size_t count() const { return segments.size() + planes.size(); }

  // Wall k (segments first, then planes) seen from a particle centre.
  WallContactPoint closest(std::size_t k, double x, double y, double z) const {
    if (k < segments.size()) return segments[k].closest(x, z);
    const PlaneWallY& p = planes[k - segments.size()];
    return {{0, p.normal_y, 0}, (y - p.y_m) * p.normal_y};
  }

  bool enabled(std::size_t k) const { return k >= segments.size() || segment_enabled[k]; }
};

}  // namespace dem
