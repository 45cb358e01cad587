// A periodic slab thinner than two interaction ranges: a particle meets a neighbour through two
// images at once, and both contacts act (docs/physics.md, Hopper, fill and discharge, periodic
// thickness).
#include <gtest/gtest.h>

#include "verification_support.hpp"

namespace {

using namespace verification;

double hertz_force(double overlap_m, double effective_radius_m) {
  return 4.0 / 3.0 * effective_youngs_modulus() * std::sqrt(effective_radius_m) *
         std::pow(overlap_m, 1.5);
}

// Two spheres in a slab L = 1.5 d, at y = 0.5 d and 1.2 d: through image 0 they overlap by
// 0.3 d (pushing A towards -y), through image +1 by 0.2 d (pushing A towards +y).
TEST(PeriodicImages, BothImagesOfANeighbourInReachAct) {
  const double length = 1.5 * kDiameter;
  dem::SystemConfig c =
      base_config(dem::ContactModel::hertz_mindlin, 1e-7,
                  {{-5 * kDiameter, 0, -5 * kDiameter}, {5 * kDiameter, length, 5 * kDiameter}});
  c.periodic_y = true;
  dem::ParticleSystem system(c);
  system.add_particle({0, 0.5 * kDiameter, 0}, {}, kRadius, kDensity);
  system.add_particle({0, 1.2 * kDiameter, 0}, {}, kRadius, kDensity);
  system.advance(0);  // forces at rest, nothing moves
  const double expected =
      hertz_force(0.2 * kDiameter, 0.5 * kRadius) - hertz_force(0.3 * kDiameter, 0.5 * kRadius);
  const dem::ParticleState a = system.particle(0), b = system.particle(1);
  EXPECT_NEAR(a.force_n.y, expected, 1e-12 * std::abs(expected));
  EXPECT_EQ(b.force_n.y, -a.force_n.y);
  EXPECT_EQ(a.force_n.x, 0);
  EXPECT_EQ(a.force_n.z, 0);
  EXPECT_LT(expected, 0);  // the deeper overlap wins
}

// A liquid bridge (pair state kept in the neighbour list) survives the pair drifting across the
// periodic boundary, where the rebuild wraps the particles' y and renumbers their images.
TEST(PeriodicImages, BridgeSurvivesWrappingAcrossTheBoundary) {
  const double length = 2.5 * kDiameter;
  dem::SystemConfig c =
      base_config(dem::ContactModel::hertz_mindlin, 0.02 * rayleigh_time(),
                  {{-5 * kDiameter, 0, -5 * kDiameter}, {5 * kDiameter, length, 5 * kDiameter}});
  c.periodic_y = true;
  c.liquid.surface_tension_n_m = 0.072;
  c.liquid.reference_radius_m = kRadius;
  c.liquid.bridge_volume_m3 = 0.04 * kRadius * kRadius * kRadius;
  dem::ParticleSystem system(c);
  // Touching along y across the boundary: the bridge forms at once.
  system.add_particle({0, 0.4 * kDiameter, 0}, {}, kRadius, kDensity);
  system.add_particle({0, length - 0.6 * kDiameter, 0}, {}, kRadius, kDensity);
  system.advance(1);
  ASSERT_EQ(system.bridge_count(), 1);
  // Open a gap of half the rupture distance: only the kept state holds the bridge now (it does
  // not re-form without contact), then carry both along -y by more than the slab.
  const double rupture = c.liquid.rupture_distance_m();
  const double speed = 0.5;  // m/s
  const auto opening_steps = static_cast<std::int64_t>(0.5 * rupture / (2 * speed * c.time_step_s));
  for (std::int64_t k = 0; k < opening_steps; ++k) {
    system.set_velocity(0, {0, speed, 0});
    system.set_velocity(1, {0, -speed, 0});
    system.advance(1);
  }
  const auto steps = static_cast<std::int64_t>(1.2 * length / speed / c.time_step_s);
  for (std::int64_t k = 0; k < steps; ++k) {
    system.set_velocity(0, {0, -speed, 0});
    system.set_velocity(1, {0, -speed, 0});
    system.advance(1);
    ASSERT_EQ(system.bridge_count(), 1) << "step " << k;
  }
  // Still apart, held by the bridge alone: it pulls particle 0 towards the image of 1 below it.
  EXPECT_LT(system.particle(0).force_n.y, 0);
  EXPECT_GT(system.neighbor_rebuilds(), 2);
  for (std::size_t i = 0; i < 2; ++i) {
    const double y = system.particle(i).position_m.y;
    EXPECT_GT(y, -0.5 * kDiameter);
    EXPECT_LT(y, length + 0.5 * kDiameter);
  }
}

}  // namespace
