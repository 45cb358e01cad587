// Collisions through the periodic y boundary.
//
// Two equal spheres sit on either side of the boundary of a periodic domain y in [0, L]
// (y = 0.6 d and y = L - 0.6 d, same x and z), so that their nearest images are 1.2 d apart,
// and move away from each other in the domain, i.e. toward each other through the boundary.
// They must collide head-on through the boundary exactly as in open space: an elastic Hertz
// impact (e = 1, no friction) at relative speed v, which reverses both velocities, with the peak
// force (4/3) E* sqrt(R*) delta_max^(3/2) of the classical solution (the impact test's
// tolerances: 0.1% on the peak force, 1e-4 on the rebound speeds, dt = t_c/200).
//
// L is 2.5 d (the hopper's thickness: the cell grid has a single cell along y), 3.4 d (three
// cells, the smallest periodic stencil) and 10 d (nine cells).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "verification_support.hpp"

namespace {

using namespace verification;

constexpr double kApproachSpeed = 0.5;  // m/s, relative

struct PeriodicImpact {
  bool collided = false;
  bool separated = false;
  double peak_force_n = 0;
  double velocity_after_0 = 0, velocity_after_1 = 0;  // y components after the contact
  double min_y = 1e300, max_y = -1e300;               // over the run, m
  double momentum_after = 0;
};

PeriodicImpact run_through_boundary(double length_y, bool periodic, double dt) {
  dem::SystemConfig config = base_config(dem::ContactModel::hertz_mindlin, dt,
                                         {{-0.01, 0, -0.01}, {0.01, length_y, 0.01}});
  config.periodic_y = periodic;
  dem::ParticleSystem system(config);
  const double v = 0.5 * kApproachSpeed;
  system.add_particle({0, 0.6 * kDiameter, 0}, {0, -v, 0}, kRadius, kDensity);
  system.add_particle({0, length_y - 0.6 * kDiameter, 0}, {0, v, 0}, kRadius, kDensity);

  PeriodicImpact r;
  // Gap 0.2 d at v: 0.8 ms; the contact ~0.1 ms; run for at most three times that.
  const auto max_steps = static_cast<std::int64_t>(3 * 0.2 * kDiameter / kApproachSpeed / dt);
  for (std::int64_t step = 0; step < max_steps; ++step) {
    system.advance(1);
    const dem::ParticleState a = system.particle(0), b = system.particle(1);
    r.min_y = std::min({r.min_y, a.position_m.y, b.position_m.y});
    r.max_y = std::max({r.max_y, a.position_m.y, b.position_m.y});
    const bool touching = !is_zero(a.force_n);
    if (touching) {
      r.collided = true;
      r.peak_force_n = std::max(r.peak_force_n, std::abs(a.force_n.y));
      // Along y only: the images are aligned in x and z.
      EXPECT_EQ(a.force_n.x, 0);
      EXPECT_EQ(a.force_n.z, 0);
      EXPECT_EQ(a.force_n.y, -b.force_n.y);
    } else if (r.collided) {
      r.separated = true;
      r.velocity_after_0 = a.velocity_m_s.y;
      r.velocity_after_1 = b.velocity_m_s.y;
      r.momentum_after = total_momentum(system).y;
      break;
    }
  }
  return r;
}

double hertz_step() {
  return hertz_impact(0.5 * sphere_mass(kRadius), 0.5 * kRadius, effective_youngs_modulus(),
                      kApproachSpeed)
             .contact_time_s /
         200;
}

class PeriodicBoundary : public ::testing::TestWithParam<double> {};

TEST_P(PeriodicBoundary, SpheresCollideThroughTheBoundary) {
  const double length_y = GetParam() * kDiameter;
  const HertzImpact expected = hertz_impact(0.5 * sphere_mass(kRadius), 0.5 * kRadius,
                                            effective_youngs_modulus(), kApproachSpeed);
  const PeriodicImpact r = run_through_boundary(length_y, true, hertz_step());

  ASSERT_TRUE(r.collided) << "the spheres did not meet through the periodic boundary";
  ASSERT_TRUE(r.separated) << "the contact did not end";
  // Elastic: sphere 0 (which left through y = 0) comes back up, sphere 1 comes back down.
  EXPECT_NEAR(r.velocity_after_0 / (0.5 * kApproachSpeed), 1.0, 1e-4);
  EXPECT_NEAR(r.velocity_after_1 / (-0.5 * kApproachSpeed), 1.0, 1e-4);
  EXPECT_NEAR(r.momentum_after, 0, 1e-15 * sphere_mass(kRadius) * kApproachSpeed);
  EXPECT_NEAR(r.peak_force_n / expected.peak_force_n, 1.0, 1e-3);
  // Positions are wrapped into [0, L) at each neighbour-list rebuild, so between rebuilds they
  // stray at most half a skin outside.
  const double skin = 0.1 * kDiameter;
  EXPECT_GE(r.min_y, -0.5 * skin);
  EXPECT_LE(r.max_y, length_y + 0.5 * skin);

  std::printf("  L = %.1f d: peak force %.5g N vs %.5g (%+.4f%%), v_after %.6f, %.6f m/s\n",
              GetParam(), r.peak_force_n, expected.peak_force_n,
              100 * (r.peak_force_n / expected.peak_force_n - 1), r.velocity_after_0,
              r.velocity_after_1);
}

INSTANTIATE_TEST_SUITE_P(Lengths, PeriodicBoundary, ::testing::Values(2.5, 3.4, 10.0),
                         [](const ::testing::TestParamInfo<double>& info) {
                           std::string name = "L";
                           name += std::to_string(static_cast<int>(std::lround(info.param * 10)));
                           name += "tenths_d";
                           return name;
                         });

// The control: without periodicity the same spheres simply fly apart.
TEST(PeriodicControl, OpenDomainSpheresDoNotMeet) {
  const PeriodicImpact r = run_through_boundary(10 * kDiameter, false, hertz_step());
  EXPECT_FALSE(r.collided);
}

}  // namespace
