// Slide to roll: a sphere set down on a floor with horizontal velocity v0 and no spin slides,
// decelerated by Coulomb friction mu m g and spun up by its torque mu m g R, until its contact
// point sticks (pure rolling, v = omega R). The angular momentum about the contact point,
// m v R + I omega with I = (2/5) m R^2, is conserved throughout (friction acts at the contact
// point, gravity and the normal force on the vertical through it), hence
//   v_roll = (5/7) v0,  reached at t_roll = 2 v0 / (7 mu g),  with dv/dt = -mu g before.
//
// Tolerances (the brief asks 1%). The analytic result assumes F_n = m g exactly: the sphere is
// placed at its static overlap, so the normal force only fluctuates by rounding (|v_z| stays
// ~1e-15 m/s). The tangential spring needs mu m g / k_t ~ 3e-8 m of slip (3e-7 s, 3e-5 of
// t_roll) to reach the Coulomb limit, and near sticking the spring-dashpot lets the force fall
// below mu F_n a fraction of its period (~3e-4 s) early: t_roll to 0.2%. Since
// m v R + I omega is conserved, v = (5/7) v0 + (2/7) (v - omega R) at every step, so the speed
// when the slip first vanishes is (5/7) v0 to the rounding of that balance (the engine's lever
// arm is R, the one in the balance): 0.1%, and the balance itself to 1e-9 at every step. On
// sticking, the spring rings at its tangential frequency with a slip amplitude
// mu m g / sqrt(k_t (2/7) m) ~ 0.8% of v, damped (e = 0.5, zeta = 0.22) over ~60 periods
// before the end at 3 t_roll: final v and omega R to 0.1%.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>

#include "verification_support.hpp"

namespace {

using namespace verification;

constexpr double kSlideSpeed = 0.1;  // m/s
constexpr double kFriction = 0.3;
constexpr double kWallRestitution = 0.5;

struct Slide {
  double roll_time_s = -1;        // first zero of the slip velocity v - omega R, interpolated
  double speed_at_roll_m_s = 0;   // v at that step
  double speed_half_way_m_s = 0;  // v at t_roll / 2 (analytic t_roll)
  double final_speed_m_s = 0;
  double final_surface_speed_m_s = 0;  // omega_y R
  double max_angular_momentum_error = 0;
  double max_lateral = 0;  // largest |v_y|, |omega_x| R, |omega_z| R seen
  double max_vertical_speed = 0;
};

double static_overlap(dem::ContactModel model) {
  const double weight = sphere_mass(kRadius) * kGravity;
  // Walton-Braun seated from rest is on its loading line, k1 = kLinearStiffness.
  if (model != dem::ContactModel::hertz_mindlin) return weight / kLinearStiffness;
  // m g = (4/3) E* sqrt(R) delta^(3/2).
  return std::pow(weight / (4.0 / 3.0 * effective_youngs_modulus() * std::sqrt(kRadius)),
                  2.0 / 3.0);
}

double time_step_for(dem::ContactModel model) {
  if (model == dem::ContactModel::hertz_mindlin) return 0.02 * rayleigh_time();
  if (model == dem::ContactModel::walton_braun) {
    return walton_braun_contact_time(kLinearStiffness, sphere_mass(kRadius), kWallRestitution) /
           100;
  }
  return linear_contact_time(kLinearStiffness, sphere_mass(kRadius), kWallRestitution) / 100;
}

Slide slide(dem::ContactModel model) {
  const double dt = time_step_for(model);
  dem::SystemConfig config = base_config(model, dt, {{-0.01, -0.01, -0.005}, {0.02, 0.01, 0.01}});
  config.gravity_m_s2 = kGravity;
  config.particle_wall = {kWallRestitution, kFriction, 0.0};
  config.segment_walls = {floor_wall()};
  dem::ParticleSystem system(config);
  system.add_particle({0, 0, kRadius - static_overlap(model)}, {kSlideSpeed, 0, 0}, kRadius,
                      kDensity);

  const double m = sphere_mass(kRadius);
  const double inertia = 0.4 * m * kRadius * kRadius;
  const double angular_momentum_0 = m * kSlideSpeed * kRadius;
  const double roll_time = 2 * kSlideSpeed / (7 * kFriction * kGravity);
  const auto half_way_step = static_cast<std::int64_t>(std::lround(0.5 * roll_time / dt));
  const auto steps = static_cast<std::int64_t>(3 * roll_time / dt);

  Slide s;
  double previous_slip = kSlideSpeed, time = 0;
  for (std::int64_t step = 1; step <= steps; ++step) {
    system.advance(1);
    time += dt;
    const dem::ParticleState p = system.particle(0);
    EXPECT_NE(p.force_n.z, 0) << "the sphere lost contact with the floor at step " << step;
    const double v = p.velocity_m_s.x, surface = p.spin_rad_s.y * kRadius;
    const double slip = v - surface;
    if (s.roll_time_s < 0 && slip <= 0) {
      s.roll_time_s = time - dt * slip / (slip - previous_slip);
      s.speed_at_roll_m_s = v;
    }
    if (step == half_way_step) s.speed_half_way_m_s = v;
    const double angular_momentum = m * v * kRadius + inertia * p.spin_rad_s.y;
    s.max_angular_momentum_error =
        std::max(s.max_angular_momentum_error, std::abs(angular_momentum / angular_momentum_0 - 1));
    for (double lateral : {p.velocity_m_s.y, p.spin_rad_s.x * kRadius, p.spin_rad_s.z * kRadius}) {
      s.max_lateral = std::max(s.max_lateral, std::abs(lateral));
    }
    s.max_vertical_speed = std::max(s.max_vertical_speed, std::abs(p.velocity_m_s.z));
    previous_slip = slip;
  }
  const dem::ParticleState p = system.particle(0);
  s.final_speed_m_s = p.velocity_m_s.x;
  s.final_surface_speed_m_s = p.spin_rad_s.y * kRadius;
  return s;
}

class SlideToRoll : public ::testing::TestWithParam<dem::ContactModel> {};

TEST_P(SlideToRoll, ReachesFiveSeventhsOfLaunchSpeed) {
  const Slide s = slide(GetParam());
  const double v_roll = 5.0 / 7.0 * kSlideSpeed;
  const double t_roll = 2 * kSlideSpeed / (7 * kFriction * kGravity);

  // Sliding phase: constant deceleration mu g.
  EXPECT_NEAR(s.speed_half_way_m_s / (kSlideSpeed - kFriction * kGravity * 0.5 * t_roll), 1.0,
              1e-3);
  ASSERT_GT(s.roll_time_s, 0) << "the sphere never stopped sliding";
  EXPECT_NEAR(s.roll_time_s / t_roll, 1.0, 2e-3);
  EXPECT_NEAR(s.speed_at_roll_m_s / v_roll, 1.0, 1e-3);

  // Rolling at the end: v = (5/7) v0 and v = omega R.
  EXPECT_NEAR(s.final_speed_m_s / v_roll, 1.0, 1e-3);
  EXPECT_NEAR(s.final_surface_speed_m_s / s.final_speed_m_s, 1.0, 1e-3);
  EXPECT_LT(s.max_angular_momentum_error, 1e-9);
  // Nothing out of the plane of motion, and the sphere stays seated (F_n = m g).
  EXPECT_EQ(s.max_lateral, 0);
  EXPECT_LT(s.max_vertical_speed, 1e-4 * kSlideSpeed);

  std::printf(
      "  t_roll %.5g s vs %.5g (%+.3f%%), v_roll %.6g vs %.6g (%+.3f%%), final v %.6g "
      "(%+.3f%%), omega R / v %.6f, max |dL/L| %.2g, max |v_z| %.2g\n",
      s.roll_time_s, t_roll, 100 * (s.roll_time_s / t_roll - 1), s.speed_at_roll_m_s, v_roll,
      100 * (s.speed_at_roll_m_s / v_roll - 1), s.final_speed_m_s,
      100 * (s.final_speed_m_s / v_roll - 1), s.final_surface_speed_m_s / s.final_speed_m_s,
      s.max_angular_momentum_error, s.max_vertical_speed);
}

INSTANTIATE_TEST_SUITE_P(EveryModel, SlideToRoll,
                         ::testing::Values(dem::ContactModel::hertz_mindlin,
                                           dem::ContactModel::linear_spring_dashpot,
                                           dem::ContactModel::walton_braun),
                         contact_model_test_name);

// A sphere released from rest on an inclined segment wall (the hopper's inclined walls are such
// segments), the plane of motion being xz. With the slope angle theta and the friction
// coefficient mu:
//   mu >= (2/7) tan theta: it rolls without slipping, a = (5/7) g sin theta, omega R = v;
//   mu <  (2/7) tan theta: it slides, a = g (sin theta - mu cos theta), and spins up at
//                          dω/dt = (5/2) mu g cos theta / R.
// Placed at its static overlap under m g cos theta, the sphere keeps F_n = m g cos theta; the
// only transient is the tangential spring loading to the friction force (~1e-8 m of slip) and
// its damped ringing (slip amplitude below 1e-4 m/s, 0.1% of the speed reached). The speed and
// spin after 20 ms are asked to 0.5%, the rolling condition (slip / v) to 1e-3.
struct InclineRun {
  dem::Vec3 velocity, spin;
  double elapsed_s = 0;
  bool kept_contact = true;
};

InclineRun release_on_incline(double theta, double friction, double duration_s) {
  const double dt = 0.02 * rayleigh_time();
  dem::SystemConfig config = base_config(dem::ContactModel::hertz_mindlin, dt,
                                         {{-0.01, -0.005, -0.01}, {0.01, 0.005, 0.01}});
  config.gravity_m_s2 = kGravity;
  config.particle_wall = {kWallRestitution, friction, 0.0};
  const double c = std::cos(theta), s = std::sin(theta), half_length = 0.02;
  config.segment_walls = {{-half_length * c, -half_length * s, half_length * c, half_length * s}};
  dem::ParticleSystem system(config);
  const double weight_normal = sphere_mass(kRadius) * kGravity * c;
  const double overlap = std::pow(
      weight_normal / (4.0 / 3.0 * effective_youngs_modulus() * std::sqrt(kRadius)), 2.0 / 3.0);
  const dem::Vec3 normal{-s, 0, c};  // from the slope to the sphere
  system.add_particle((kRadius - overlap) * normal, {}, kRadius, kDensity);

  InclineRun r;
  const auto steps = static_cast<std::int64_t>(std::lround(duration_s / dt));
  for (std::int64_t step = 0; step < steps; ++step) {
    system.advance(1);
    r.kept_contact = r.kept_contact && !is_zero(system.particle(0).force_n);
  }
  r.elapsed_s = static_cast<double>(steps) * dt;
  r.velocity = system.particle(0).velocity_m_s;
  r.spin = system.particle(0).spin_rad_s;
  return r;
}

TEST(Incline, RollsWithoutSlippingAtFiveSeventhsGSinTheta) {
  const double theta = std::numbers::pi / 6, friction = 0.5;  // (2/7) tan 30 deg = 0.165
  const InclineRun r = release_on_incline(theta, friction, 0.02);
  const dem::Vec3 down_slope{-std::cos(theta), 0, -std::sin(theta)};
  const double speed = dem::dot(r.velocity, down_slope);
  const double expected = 5.0 / 7.0 * kGravity * std::sin(theta) * r.elapsed_s;
  EXPECT_TRUE(r.kept_contact);
  EXPECT_NEAR(speed / expected, 1.0, 5e-3);
  // Down the slope towards -x: the spin is about -y, omega R = v.
  EXPECT_NEAR(-r.spin.y * kRadius / speed, 1.0, 1e-3);
  // The velocity stays in the slope.
  EXPECT_LT(std::abs(dem::dot(r.velocity, dem::Vec3{-std::sin(theta), 0, std::cos(theta)})),
            1e-4 * speed);
  std::printf("  rolling: v %.6g m/s vs %.6g (%+.3f%%), omega R / v %.6f\n", speed, expected,
              100 * (speed / expected - 1), -r.spin.y * kRadius / speed);
}

TEST(Incline, SlidesWithCoulombFrictionBelowTheRollingThreshold) {
  const double theta = std::numbers::pi / 6, friction = 0.1;
  const InclineRun r = release_on_incline(theta, friction, 0.02);
  const dem::Vec3 down_slope{-std::cos(theta), 0, -std::sin(theta)};
  const double speed = dem::dot(r.velocity, down_slope);
  const double expected_speed =
      kGravity * (std::sin(theta) - friction * std::cos(theta)) * r.elapsed_s;
  const double expected_spin = 2.5 * friction * kGravity * std::cos(theta) / kRadius * r.elapsed_s;
  EXPECT_TRUE(r.kept_contact);
  EXPECT_NEAR(speed / expected_speed, 1.0, 5e-3);
  EXPECT_NEAR(-r.spin.y / expected_spin, 1.0, 5e-3);
  std::printf("  sliding: v %.6g m/s vs %.6g (%+.3f%%), omega %.6g rad/s vs %.6g (%+.3f%%)\n",
              speed, expected_speed, 100 * (speed / expected_speed - 1), -r.spin.y, expected_spin,
              100 * (-r.spin.y / expected_spin - 1));
}

}  // namespace
