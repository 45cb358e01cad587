#include "hopper_geometry.hpp"

#include <cmath>
#include <numbers>

namespace dem {

double HopperGeometry::transition_height_m(const HopperSpec& h) {
  if (h.half_angle_deg >= 90) return 0;
  const double angle_rad = h.half_angle_deg * std::numbers::pi / 180;
  return 0.5 * (h.bin_width_m - h.outlet_width_m) / std::tan(angle_rad);
}

std::vector<SegmentWall> HopperGeometry::segment_walls(const HopperSpec& h,
                                                       double lip_curvature_1_m) {
  const double half_bin = 0.5 * h.bin_width_m;
  const double half_outlet = 0.5 * h.outlet_width_m;
  const double z_t = transition_height_m(h);
  const double lip = lip_curvature_1_m;
  // Each runs with the bin on its left (SegmentWall): the floor's underside is its back face.
  return {
      {-half_bin, h.bin_height_m, -half_bin, z_t},  // left side
      {half_bin, z_t, half_bin, h.bin_height_m},    // right side
      {-half_bin, z_t, -half_outlet, 0, 0, lip},    // left incline (flat when theta = 90)
      {half_outlet, 0, half_bin, z_t, lip, 0},      // right incline
      {-half_outlet, 0, half_outlet, 0, lip, lip},  // gate, index kGateWall
  };
}

std::vector<PlaneWallY> HopperGeometry::plane_walls(const HopperSpec& h) {
  if (h.thickness_boundary == ThicknessBoundary::periodic) return {};
  return {{0, 1}, {h.thickness_m, -1}};
}

}  // namespace dem
