// Head-on elastic impact of two equal Hertz spheres against the classical solution (Johnson,
// Contact Mechanics, section 11.1): maximum overlap, peak force and contact duration
//   delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5),  F_max = (4/3) E* sqrt(R*) delta_max^(3/2),
//   t_c = 2.9432 delta_max / v,
// with v the relative approach speed, m* = m/2, R* = R/2 (no gravity, no friction, e = 1).
//
// Tolerances: with dt = t_c/200 the scheme (velocity Verlet, symplectic for this conservative
// force) resolves the oscillation to O((dt/t_c)^2) ~ 1e-4 in amplitude; the remaining errors
// are sampling ones. The peak force and overlap are read at the steps, within dt/2 of the true
// peak, where F = F_max (1 - O((pi dt / t_c)^2)) ~ 1e-4 low. The contact duration is taken
// between the zero crossings of the overlap interpolated linearly between steps; near the
// crossings the overlap is linear in time up to O(dt^2 a) terms, 1e-4 of t_c. The brief's 2% is
// thus generous: the test asks 0.1% of t_c, F_max and delta_max (measured: 1e-5), and that the
// rebound restores the approach speed to 1e-4 (the energy error of the symplectic step is
// O((dt/t_c)^2); measured 1e-6).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "verification_support.hpp"

namespace {

using namespace verification;

TEST(HertzImpact, ContactTimeConstantIsTwoPointNineFour) {
  // 2 int_0^1 du / sqrt(1 - u^(5/2)) = 2.9432 (Johnson eq. 11.24 quotes 2.94).
  EXPECT_NEAR(hertz_contact_time_constant(), 2.9432, 1e-4);
}

struct ImpactMeasurement {
  double max_overlap_m = 0;
  double peak_force_n = 0;
  double contact_time_s = 0;
  double velocity_after_0 = 0, velocity_after_1 = 0;  // x components once apart
  double momentum_after = 0;
};

// Spheres of radii r0 and r1 approaching head-on along x at relative speed v, in the frame of
// their centre of mass (the elastic rebound reverses both velocities).
ImpactMeasurement collide(double r0, double r1, double approach_speed_m_s, double dt) {
  dem::SystemConfig config = base_config(dem::ContactModel::hertz_mindlin, dt,
                                         {{-0.02, -0.01, -0.01}, {0.02, 0.01, 0.01}});
  dem::ParticleSystem system(config);
  const double m0 = sphere_mass(r0), m1 = sphere_mass(r1);
  const double gap = 0.05 * kDiameter;  // surface gap at t = 0
  system.add_particle({-r0 - 0.5 * gap, 0, 0}, {approach_speed_m_s * m1 / (m0 + m1), 0, 0}, r0,
                      kDensity);
  system.add_particle({r1 + 0.5 * gap, 0, 0}, {-approach_speed_m_s * m0 / (m0 + m1), 0, 0}, r1,
                      kDensity);

  ImpactMeasurement m;
  auto overlap_now = [&system, r0, r1] {
    return r0 + r1 - (system.particle(1).position_m.x - system.particle(0).position_m.x);
  };
  double previous_overlap = overlap_now();
  double time = 0, start = -1, end = -1;
  const std::int64_t max_steps = static_cast<std::int64_t>(10 * gap / approach_speed_m_s / dt);
  for (std::int64_t step = 0; step < max_steps && end < 0; ++step) {
    system.advance(1);
    time += dt;
    const double overlap = overlap_now();
    // Linear interpolation of the zero crossing between the two steps.
    const double crossing = time - dt * overlap / (overlap - previous_overlap);
    if (previous_overlap <= 0 && overlap > 0) start = crossing;
    if (previous_overlap > 0 && overlap <= 0) end = crossing;
    m.max_overlap_m = std::max(m.max_overlap_m, overlap);
    const dem::ParticleState p0 = system.particle(0);
    m.peak_force_n = std::max(m.peak_force_n, std::abs(p0.force_n.x));
    // The force is along the line of centres only.
    EXPECT_EQ(p0.force_n.y, 0);
    EXPECT_EQ(p0.force_n.z, 0);
    previous_overlap = overlap;
  }
  EXPECT_GE(start, 0) << "no contact";
  EXPECT_GT(end, start) << "the contact did not end";
  m.contact_time_s = end - start;
  m.velocity_after_0 = system.particle(0).velocity_m_s.x;
  m.velocity_after_1 = system.particle(1).velocity_m_s.x;
  m.momentum_after = total_momentum(system).x;
  return m;
}

void expect_hertz_solution(const ImpactMeasurement& measured, const HertzImpact& expected,
                           double v0_before, double v1_before, double momentum_scale) {
  EXPECT_NEAR(measured.contact_time_s / expected.contact_time_s, 1.0, 1e-3);
  EXPECT_NEAR(measured.peak_force_n / expected.peak_force_n, 1.0, 1e-3);
  EXPECT_NEAR(measured.max_overlap_m / expected.max_overlap_m, 1.0, 1e-3);
  // Elastic, in the centre-of-mass frame: both velocities reverse; momentum stays zero.
  EXPECT_NEAR(measured.velocity_after_0 / -v0_before, 1.0, 1e-4);
  EXPECT_NEAR(measured.velocity_after_1 / -v1_before, 1.0, 1e-4);
  EXPECT_NEAR(measured.momentum_after, 0, 1e-14 * momentum_scale);

  std::printf(
      "    t_c %.5g s vs %.5g (%+.4f%%), F_max %.5g N vs %.5g (%+.4f%%), "
      "delta_max %.5g m vs %.5g (%+.4f%%), v_out/v_in %.7f\n",
      measured.contact_time_s, expected.contact_time_s,
      100 * (measured.contact_time_s / expected.contact_time_s - 1), measured.peak_force_n,
      expected.peak_force_n, 100 * (measured.peak_force_n / expected.peak_force_n - 1),
      measured.max_overlap_m, expected.max_overlap_m,
      100 * (measured.max_overlap_m / expected.max_overlap_m - 1),
      measured.velocity_after_1 / -v1_before);
}

class HertzImpactSpeed : public ::testing::TestWithParam<double> {};

TEST_P(HertzImpactSpeed, EqualSpheresMatchClassicalHertzSolution) {
  const double v = GetParam();
  const double m = sphere_mass(kRadius);
  // m* = m/2, R* = R/2 (docs/physics.md, Contact).
  const HertzImpact expected = hertz_impact(0.5 * m, 0.5 * kRadius, effective_youngs_modulus(), v);
  const ImpactMeasurement measured = collide(kRadius, kRadius, v, expected.contact_time_s / 200);
  std::printf("  v = %.2f m/s\n", v);
  expect_hertz_solution(measured, expected, 0.5 * v, -0.5 * v, m * v);
}

// Speeds from gentle to fast: t_c scales as v^(-1/5), F_max as v^(6/5).
INSTANTIATE_TEST_SUITE_P(Speeds, HertzImpactSpeed, ::testing::Values(0.05, 0.5, 3.0),
                         [](const ::testing::TestParamInfo<double>& info) {
                           std::string name = "v";
                           name += std::to_string(static_cast<int>(info.param * 100));
                           name += "cm_s";
                           return name;
                         });

// Unequal spheres (R and 2R): the pair's R* = R1 R2/(R1 + R2) = 2R/3 and m* = m1 m2/(m1 + m2).
TEST(HertzImpact, UnequalSpheresUseEffectiveRadiusAndMass) {
  const double r0 = kRadius, r1 = 2 * kRadius, v = 0.5;
  const double m0 = sphere_mass(r0), m1 = sphere_mass(r1);
  const HertzImpact expected =
      hertz_impact(m0 * m1 / (m0 + m1), r0 * r1 / (r0 + r1), effective_youngs_modulus(), v);
  const ImpactMeasurement measured = collide(r0, r1, v, expected.contact_time_s / 200);
  expect_hertz_solution(measured, expected, v * m1 / (m0 + m1), -v * m0 / (m0 + m1), m0 * v);
}

// A sphere against a wall: R* = R, m* = m (docs/physics.md, Contact). No gravity, elastic.
TEST(HertzImpact, SphereOnWallUsesItsOwnRadiusAndMass) {
  const double v = 0.5;
  const HertzImpact expected =
      hertz_impact(sphere_mass(kRadius), kRadius, effective_youngs_modulus(), v);
  const double dt = expected.contact_time_s / 200;
  dem::SystemConfig config = base_config(dem::ContactModel::hertz_mindlin, dt,
                                         {{-0.01, -0.01, -0.005}, {0.01, 0.01, 0.01}});
  config.segment_walls = {floor_wall()};
  dem::ParticleSystem system(config);
  const double gap = 0.05 * kDiameter;
  system.add_particle({0, 0, kRadius + gap}, {0, 0, -v}, kRadius, kDensity);

  double time = 0, start = -1, end = -1, max_overlap = 0, peak_force = 0;
  double previous_overlap = -gap;
  for (std::int64_t step = 0; step < static_cast<std::int64_t>(10 * gap / v / dt) && end < 0;
       ++step) {
    system.advance(1);
    time += dt;
    const dem::ParticleState p = system.particle(0);
    const double overlap = kRadius - p.position_m.z;
    const double crossing = time - dt * overlap / (overlap - previous_overlap);
    if (previous_overlap <= 0 && overlap > 0) start = crossing;
    if (previous_overlap > 0 && overlap <= 0) end = crossing;
    max_overlap = std::max(max_overlap, overlap);
    peak_force = std::max(peak_force, p.force_n.z);
    previous_overlap = overlap;
  }
  ASSERT_GE(start, 0);
  ASSERT_GT(end, start);
  EXPECT_NEAR((end - start) / expected.contact_time_s, 1.0, 1e-3);
  EXPECT_NEAR(peak_force / expected.peak_force_n, 1.0, 1e-3);
  EXPECT_NEAR(max_overlap / expected.max_overlap_m, 1.0, 1e-3);
  EXPECT_NEAR(system.particle(0).velocity_m_s.z / v, 1.0, 1e-4);
  std::printf("    wall: t_c %.5g s vs %.5g, F_max %.5g N vs %.5g\n", end - start,
              expected.contact_time_s, peak_force, expected.peak_force_n);
}

}  // namespace
