// Constant-torque rolling resistance (docs/physics.md, Contact, rolling_resistance.hpp): a sphere
// rolling without slip on a floor under M_r = mu_r R |F_n| decelerates uniformly. With friction
// force F and I = (2/5) m R^2, m dv/dt = F and I dw/dt = -F R - M_r with v = w R give
//   dv/dt = -M_r / (1.4 m R) = -(5/7) mu_r g   (F_n = m g, R* = R for a wall)
// until it stops, and then it stays stopped.
#include <gtest/gtest.h>

#include "verification_support.hpp"

namespace {

using namespace verification;

dem::ParticleSystem rolling_sphere(double rolling_coefficient, double speed_m_s) {
  const double dt = 0.02 * rayleigh_time();
  dem::SystemConfig c =
      base_config(dem::ContactModel::hertz_mindlin, dt, {{-0.1, -0.01, -0.01}, {0.1, 0.01, 0.01}});
  c.gravity_m_s2 = kGravity;
  c.particle_wall = {0.5, 0.5, rolling_coefficient};
  c.particle_particle = c.particle_wall;
  c.segment_walls = {floor_wall()};
  dem::ParticleSystem system(c);
  // Resting at its static Hertz overlap, rolling: v = w R, spin about -y for motion along +x.
  const double weight = sphere_mass(kRadius) * kGravity;
  const double overlap =
      std::pow(weight / (4.0 / 3.0 * effective_youngs_modulus() * std::sqrt(kRadius)), 2.0 / 3.0);
  system.add_particle({-0.05, 0, kRadius - overlap}, {speed_m_s, 0, 0}, kRadius, kDensity,
                      {0, speed_m_s / kRadius, 0});
  return system;
}

TEST(RollingResistance, RollingSphereDeceleratesAtFiveSeventhsMuRG) {
  const double mu_r = 0.1, v0 = 0.05;
  dem::ParticleSystem system = rolling_sphere(mu_r, v0);
  const double dt = system.config().time_step_s;
  const double expected = 5.0 / 7.0 * mu_r * kGravity;  // m/s^2
  // Let the contact's small start-up transient pass, then measure the slope over 20 ms.
  system.advance(static_cast<std::int64_t>(0.005 / dt));
  const double v1 = system.particle(0).velocity_m_s.x;
  const auto steps = static_cast<std::int64_t>(0.02 / dt);
  system.advance(steps);
  const double v2 = system.particle(0).velocity_m_s.x;
  const double deceleration = (v1 - v2) / (steps * dt);
  // The Hertz normal force oscillates a little about m g after the start; 1% covers it.
  EXPECT_NEAR(deceleration, expected, 0.01 * expected);
  // Still rolling without slip: w R = v within 1%.
  const auto p = system.particle(0);
  EXPECT_NEAR(p.spin_rad_s.y * kRadius, p.velocity_m_s.x, 0.01 * p.velocity_m_s.x);
}

TEST(RollingResistance, RollingSphereStopsWhereTheClosedFormSays) {
  const double mu_r = 0.1, v0 = 0.05;
  dem::ParticleSystem system = rolling_sphere(mu_r, v0);
  const double x0 = system.particle(0).position_m.x;
  const double a = 5.0 / 7.0 * mu_r * kGravity;
  const double stop_time = v0 / a;
  system.advance(static_cast<std::int64_t>(2 * stop_time / system.config().time_step_s));
  const auto p = system.particle(0);
  // Distance v0^2 / (2a); the constant torque chatters about zero spin once stopped, so the
  // sphere must have stopped (|v| below 1% of v0) within 2% of that distance.
  EXPECT_LT(std::abs(p.velocity_m_s.x), 0.01 * v0);
  EXPECT_NEAR(p.position_m.x - x0, v0 * v0 / (2 * a), 0.02 * v0 * v0 / (2 * a));
}

TEST(RollingResistance, ZeroCoefficientKeepsRolling) {
  dem::ParticleSystem system = rolling_sphere(0, 0.05);
  system.advance(static_cast<std::int64_t>(0.02 / system.config().time_step_s));
  EXPECT_NEAR(system.particle(0).velocity_m_s.x, 0.05, 1e-4);
}

}  // namespace
