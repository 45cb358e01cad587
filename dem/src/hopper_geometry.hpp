// The hopper of docs/physics.md, Hopper, fill and discharge as analytic walls: two vertical side
// walls, two inclined walls meeting the outlet slot at z = 0, a gate across the slot, and
// front/back planes when the thickness is not periodic.
#pragma once

#include "dem/scene.hpp"
#include "dem/system.hpp"

namespace dem {

struct HopperGeometry {
  static constexpr std::size_t kGateWall = 4;  // index of the gate among the segment walls

  // Height of the top of the inclined walls, where the vertical bin starts, m.
  static double transition_height_m(const HopperSpec& h);

  // The outlet's lips (the inclines' ends at the slot, and the gate's ends) have the curvature
  // lip_curvature_1_m (SegmentWall); every other edge bridges as a face.
  static std::vector<SegmentWall> segment_walls(const HopperSpec& h, double lip_curvature_1_m = 0);
  static std::vector<PlaneWallY> plane_walls(const HopperSpec& h);
};

}  // namespace dem
