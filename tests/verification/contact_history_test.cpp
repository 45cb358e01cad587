// The tangential spring is a history variable: xi(n+1) = xi(n) + v_t(n+1/2) dt, one increment
// per time step (docs/physics.md, Contact, "the accumulated tangential displacement"). Evaluating
// the forces again without the particles having moved must not advance it.
//
// ENGINE BUG exposed here: every force evaluation adds v_t dt to the spring
// (tangential_friction_force), and ParticleSystem::advance() evaluates the forces once more
// before its first step whenever they are marked invalid: at the very first advance(), after
// add_particle() and after set_segment_wall_enabled() (the hopper's gate opening). Each such
// re-evaluation advances every contact's spring by an extra v_t dt, so the first step of a run
// starts with xi = v_t(0) dt instead of 0, and toggling a wall changes the trajectory.
//
// Both tests use an elastic, sticking contact (e = 1: no tangential dashpot; mu = 0.9, far from
// the Coulomb limit), where the tangential force is exactly -k_t xi, so any extra increment of
// xi shows as a force change of k_t v_t dt, orders of magnitude above rounding.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>

#include "dem/laws/contact.hpp"
#include "dem/laws/hertz_mindlin.hpp"
#include "dem/laws/rolling_resistance.hpp"
#include "verification_support.hpp"

namespace {

using namespace verification;
using dem::Vec3;

constexpr double kFriction = 0.9;

// Two spheres overlapping by 0.2% of d along x, sliding past each other along y at 2 cm/s, with
// a segment wall far away (touching nothing) so that walls can be toggled.
dem::ParticleSystem sticking_pair() {
  dem::SystemConfig config = base_config(dem::ContactModel::hertz_mindlin, 0.02 * rayleigh_time(),
                                         {{-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01}});
  config.particle_particle = {1.0, kFriction, 0.0};
  config.segment_walls = {{-0.01, -0.009, 0.01, -0.009}};
  dem::ParticleSystem system(config);
  const double distance = 2 * kRadius - 0.002 * kDiameter;
  system.add_particle({0, 0, 0}, {0, 0.01, 0}, kRadius, kDensity);
  system.add_particle({distance, 0, 0}, {0, -0.01, 0}, kRadius, kDensity);
  return system;
}

// The force of particle 0 after one step, recomputed by hand from the engine's state: the
// half-step velocities are v(1) - (dt/2) F(1)/m (and likewise for the spins), the spring starts
// at zero at t = 0 and receives one increment v_t(1/2) dt.
TEST(ContactHistory, FirstStepSpringHoldsOneIncrement) {
  dem::ParticleSystem system = sticking_pair();
  const double dt = system.config().time_step_s;
  system.advance(1);
  const dem::ParticleState a = system.particle(0), b = system.particle(1);
  ASSERT_FALSE(is_zero(a.force_n));

  const Vec3 separation = a.position_m - b.position_m;
  const double distance = dem::norm(separation);
  dem::ContactGeometry g;
  g.normal = (1 / distance) * separation;
  g.overlap_m = 2 * kRadius - distance;
  g.lever_i_m = kRadius;
  g.lever_j_m = kRadius;
  g.effective_radius_m = 0.5 * kRadius;
  g.effective_mass_kg = 0.5 * a.mass_kg;
  const double inertia = 0.4 * a.mass_kg * kRadius * kRadius;
  auto half_step = [dt, inertia](const dem::ParticleState& p) {
    return std::pair{p.velocity_m_s - (0.5 * dt / p.mass_kg) * p.force_n,
                     p.spin_rad_s - (0.5 * dt / inertia) * p.torque_nm};
  };
  const auto [va, wa] = half_step(a);
  const auto [vb, wb] = half_step(b);
  dem::ContactParams<dem::HertzMindlin, dem::NoRollingResistance> params;
  params.law = dem::HertzMindlin::Params::from_material(kYoungsModulus, kPoissonRatio, 1.0);
  params.friction_coefficient = kFriction;
  Vec3 spring{};  // zero at t = 0
  const dem::ContactResult expected =
      dem::evaluate_contact(g, dem::ContactMotion{va, vb, wa, wb}, params, dt, spring);

  ASSERT_GT(std::abs(expected.force_on_i.y), 0);
  std::printf(
      "  tangential force after one step: engine %.6g N, one increment %.6g N "
      "(ratio %.4f)\n",
      a.force_n.y, expected.force_on_i.y, a.force_n.y / expected.force_on_i.y);
  EXPECT_NEAR(a.force_n.y / expected.force_on_i.y, 1.0, 1e-9)
      << "the spring received more than one increment during the first step";
  // The normal force has no history: it matches to rounding.
  EXPECT_NEAR(dem::dot(a.force_n, g.normal) / expected.normal_force_n, 1.0, 1e-12);
}

// Toggling a wall that touches nothing to the state it already has (or adding a particle far
// away) must not change the trajectory of a contact: the run must stay bitwise identical to an
// untouched one.
TEST(ContactHistory, ReevaluatingForcesDoesNotAdvanceTheSpring) {
  dem::ParticleSystem reference = sticking_pair();
  dem::ParticleSystem toggled = sticking_pair();
  reference.advance(3);
  toggled.advance(1);
  toggled.set_segment_wall_enabled(0, true);  // no change of state
  toggled.advance(2);
  const dem::ParticleState a = reference.particle(0), b = toggled.particle(0);
  ASSERT_FALSE(is_zero(a.force_n));
  std::printf("  tangential force after 3 steps: untouched %.9g N, after a wall toggle %.9g N\n",
              a.force_n.y, b.force_n.y);
  EXPECT_EQ(a.force_n.y, b.force_n.y);
  EXPECT_EQ(a.velocity_m_s.y, b.velocity_m_s.y);
}

}  // namespace
