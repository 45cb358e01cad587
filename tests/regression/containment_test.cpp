// Geometry: a filled hopper shaken hard keeps every particle inside its walls, and during
// discharge particles leave only through the outlet slot (docs/physics.md, Hopper, fill and
// discharge).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/system.hpp"
#include "fill.hpp"
#include "hopper_geometry.hpp"
#include "random.hpp"
#include "regression_support.hpp"

namespace {

dem::Scene small_scene(double half_angle_deg, dem::ThicknessBoundary boundary) {
  dem::Scene scene = regression::shipped_scene("small-flat.yaml");
  scene.particles.count = 400;
  scene.hopper.half_angle_deg = half_angle_deg;
  // Tall enough that the kicks below (up to 1 m/s, a rise of 5 cm) cannot throw a particle over
  // the open top of the bin.
  scene.hopper.bin_height_m = 0.25;
  scene.hopper.thickness_boundary = boundary;
  if (boundary == dem::ThicknessBoundary::walls)
    scene.hopper.thickness_m = 3 * scene.particles.diameter_m;
  return scene;
}

dem::ParticleSystem filled_system(const dem::Scene& scene) {
  dem::SystemConfig c;
  c.youngs_modulus_pa = scene.material.youngs_modulus_pa;
  c.poisson_ratio = scene.material.poisson_ratio;
  c.particle_particle = scene.material.particle_particle;
  c.particle_wall = scene.material.particle_wall;
  c.gravity_m_s2 = scene.gravity_m_s2;
  c.time_step_s = dem::time_step_s(scene);
  c.neighbor_skin_m = scene.numerics.neighbor_skin_m;
  const double d = scene.particles.diameter_m;
  c.domain = {
      {-0.5 * scene.hopper.bin_width_m, 0, -scene.discharge.removal_depth_m - d},
      {0.5 * scene.hopper.bin_width_m, scene.hopper.thickness_m, scene.hopper.bin_height_m + d}};
  c.periodic_y = scene.hopper.thickness_boundary == dem::ThicknessBoundary::periodic;
  c.segment_walls = dem::HopperGeometry::segment_walls(scene.hopper);
  c.plane_walls = dem::HopperGeometry::plane_walls(scene.hopper);
  c.sink_z_m = -scene.discharge.removal_depth_m;
  dem::ParticleSystem system(c);
  for (const auto& p : dem::FillLattice(scene).place()) {
    system.add_particle(p.position_m, {}, p.radius_m, scene.particles.density_kg_m3);
  }
  return system;
}

// Signed distance of a centre from the hopper's inside surface in the xz-plane: the smallest over
// the side walls, the inclines and (when closed) the gate, positive inside.
double clearance(const dem::Scene& scene, double x, double z, bool gate_closed) {
  const double half_bin = 0.5 * scene.hopper.bin_width_m;
  const double half_outlet = 0.5 * scene.hopper.outlet_width_m;
  const double theta = scene.hopper.half_angle_deg * std::numbers::pi / 180;
  double inside = half_bin - std::abs(x);
  if (std::abs(x) > half_outlet || gate_closed) {
    // The incline through (half_outlet, 0) at theta from the vertical; its inward normal points
    // up and toward the axis. For theta = 90 this is the floor z = 0.
    const double nx = -std::cos(theta), nz = std::sin(theta);
    const double along = (std::abs(x) - half_outlet) * nx + z * nz;
    inside = std::min(inside, std::abs(x) > half_outlet ? along : z);
  }
  return inside;
}

// Each wall runs with the bin on its left (dem::SegmentWall), the side where liquid bridges form:
// a point just off the middle of each wall, on that side, is inside the hopper.
TEST(Walls, EveryHopperWallFacesTheBin) {
  for (const double angle : {20.0, 45.0, 60.0, 90.0}) {
    const dem::Scene scene = small_scene(angle, dem::ThicknessBoundary::periodic);
    const double offset = 1e-4;  // m, well below every wall's length
    for (const dem::SegmentWall& w : dem::HopperGeometry::segment_walls(scene.hopper)) {
      const double dx = w.x1_m - w.x0_m, dz = w.z1_m - w.z0_m, length = std::hypot(dx, dz);
      const double x = 0.5 * (w.x0_m + w.x1_m) - offset * dz / length;
      const double z = 0.5 * (w.z0_m + w.z1_m) + offset * dx / length;
      EXPECT_NEAR(clearance(scene, x, z, true), offset, 1e-12)
          << "half-angle " << angle << ", wall from (" << w.x0_m << ", " << w.z0_m << ")";
    }
  }
}

// The fill lattice, full to capacity, puts every centre at least its radius from every wall and
// every pair apart, at every angle the study uses; in a wedge it starts at the gate, so no
// particle falls the wedge's height onto an incline.
TEST(Fill, EverySiteIsClearOfTheWallsAndOfTheOthers) {
  for (const double angle : {20.0, 30.0, 45.0, 60.0, 75.0, 89.9, 90.0}) {
    for (const auto boundary : {dem::ThicknessBoundary::periodic, dem::ThicknessBoundary::walls}) {
      dem::Scene scene = small_scene(angle, boundary);
      // The half-angle study's bin and outlet (scenes/anand2008-wet-wedge.yaml), lower.
      scene.hopper.bin_width_m = 0.12544;
      scene.hopper.outlet_width_m = 0.025088;
      scene.particles.count = dem::FillLattice(scene).capacity();
      const auto placed = dem::FillLattice(scene).place();
      ASSERT_EQ(std::ssize(placed), scene.particles.count);
      const std::string where = "half-angle " + std::to_string(angle);
      double lowest_z = placed.front().position_m.z;
      for (std::size_t i = 0; i < placed.size(); ++i) {
        const dem::Vec3& a = placed[i].position_m;
        lowest_z = std::min(lowest_z, a.z);
        ASSERT_GE(clearance(scene, a.x, a.z, true), placed[i].radius_m) << where << ", site " << i;
        if (boundary == dem::ThicknessBoundary::walls) {
          ASSERT_GE(a.y, placed[i].radius_m) << where;
          ASSERT_LE(a.y, scene.hopper.thickness_m - placed[i].radius_m) << where;
        }
        for (std::size_t j = i + 1; j < placed.size(); ++j) {
          dem::Vec3 gap = placed[j].position_m - a;
          if (boundary == dem::ThicknessBoundary::periodic) {
            gap.y -= scene.hopper.thickness_m * std::round(gap.y / scene.hopper.thickness_m);
          }
          ASSERT_GT(norm(gap), placed[i].radius_m + placed[j].radius_m)
              << where << ", sites " << i << ", " << j;
        }
      }
      EXPECT_LT(lowest_z, scene.particles.diameter_m) << where;
    }
  }
}

class Containment : public ::testing::TestWithParam<std::tuple<double, dem::ThicknessBoundary>> {};

// Every 0.02 s all particles get random velocities of up to 1 m/s (about 2 sqrt(g H) for this
// bin): far harder than any discharge. No centre may come closer to a wall than its radius less
// the overlap the health check allows (5% of d).
TEST_P(Containment, ShakenHopperKeepsEveryParticleInside) {
  const auto [angle, boundary] = GetParam();
  const dem::Scene scene = small_scene(angle, boundary);
  dem::ParticleSystem system = filled_system(scene);
  dem::SplitMix64 random(11);
  const double dt = system.config().time_step_s;
  const auto steps_between_kicks = static_cast<std::int64_t>(0.02 / dt);
  const double tolerance = 0.05 * scene.particles.diameter_m;
  for (int kick = 0; kick < 15; ++kick) {
    for (std::int64_t round = 0; round < 4; ++round) {
      system.advance(steps_between_kicks / 4);
      ASSERT_FALSE(system.check_health().has_value()) << system.check_health()->quantity;
      for (std::size_t i = 0; i < system.size(); ++i) {
        const auto p = system.particle(i);
        ASSERT_LT(p.position_m.z, scene.hopper.bin_height_m);
        ASSERT_GT(clearance(scene, p.position_m.x, p.position_m.z, true), p.radius_m - tolerance)
            << "particle " << p.id << " at x = " << p.position_m.x << ", z = " << p.position_m.z;
        if (boundary == dem::ThicknessBoundary::walls) {
          ASSERT_GT(p.position_m.y, p.radius_m - tolerance);
          ASSERT_LT(p.position_m.y, scene.hopper.thickness_m - p.radius_m + tolerance);
        }
      }
    }
    for (std::size_t i = 0; i < system.size(); ++i) {
      system.set_velocity(i, {random.symmetric(), random.symmetric(), random.symmetric()});
    }
  }
  EXPECT_EQ(system.size(), static_cast<std::size_t>(scene.particles.count));
}

INSTANTIATE_TEST_SUITE_P(FlatAndWedge, Containment,
                         ::testing::Values(std::make_tuple(90.0, dem::ThicknessBoundary::periodic),
                                           std::make_tuple(45.0, dem::ThicknessBoundary::periodic),
                                           std::make_tuple(45.0, dem::ThicknessBoundary::walls)),
                         [](const ::testing::TestParamInfo<Containment::ParamType>& info) {
                           return "HalfAngle" +
                                  std::to_string(static_cast<int>(std::get<0>(info.param))) +
                                  (std::get<1>(info.param) == dem::ThicknessBoundary::periodic
                                       ? "Periodic"
                                       : "Walls");
                         });

// With the gate open, no particle passes through the floor: below the outlet plane and beyond the
// rim, a particle is one that left through the opening and drifted sideways as it fell.
TEST(Containment, ParticlesLeaveOnlyThroughTheOutlet) {
  const dem::Scene scene = small_scene(60, dem::ThicknessBoundary::periodic);
  dem::ParticleSystem system = filled_system(scene);
  system.advance(static_cast<std::int64_t>(0.25 / system.config().time_step_s));
  system.set_segment_wall_enabled(dem::HopperGeometry::kGateWall, false);
  const double half_outlet = 0.5 * scene.hopper.outlet_width_m;
  std::size_t exits = 0;
  for (int round = 0; round < 300; ++round) {
    system.advance(50);
    exits += system.take_exits().size();
    for (std::size_t i = 0; i < system.size(); ++i) {
      const auto p = system.particle(i);
      // Beyond the rim a particle below the floor line must be clear of the floor (more than its
      // radius, less the largest overlap health allows, below it): one that came through the floor
      // would be seen inside it, since it moves far less than a radius between two looks. One that
      // left through the slot may drift sideways as it falls to the sink (2 d down), and passes.
      if (p.position_m.z < 0 && std::abs(p.position_m.x) >= half_outlet) {
        ASSERT_LT(p.position_m.z,
                  -(p.radius_m - scene.numerics.max_overlap_fraction * scene.particles.diameter_m))
            << "particle " << p.id << " inside the floor at x = " << p.position_m.x << " m";
      }
    }
  }
  EXPECT_GT(exits, 20u);
}

}  // namespace
