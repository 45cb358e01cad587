// Newton's third law and the consistency of the contact evaluation.
//
// The engine evaluates each pair once and gives particle j the exact negative of particle i's
// force, so the pair forces cancel bitwise and the sum of all contact forces in a free cluster
// vanishes to the rounding of the per-particle sums (a few ulps of the largest force, far below
// the 1e-12 of sum |F| asked). The torques are not a third-law pair: both act on the same side
// of the tangential force, tau_i = -R_i n x F_t and tau_j = -R_j n x F_t, so for equal radii
// they are equal (not opposite), bitwise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "dem/laws/contact.hpp"
#include "dem/laws/hertz_mindlin.hpp"
#include "dem/laws/linear_spring_dashpot.hpp"
#include "dem/laws/rolling_resistance.hpp"
#include "random.hpp"
#include "verification_support.hpp"

namespace {

using namespace verification;
using dem::Vec3;

void expect_bitwise_opposite(const Vec3& a, const Vec3& b) {
  EXPECT_EQ(a.x, -b.x);
  EXPECT_EQ(a.y, -b.y);
  EXPECT_EQ(a.z, -b.z);
}

void expect_bitwise_equal(const Vec3& a, const Vec3& b) {
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.z, b.z);
}

dem::SystemConfig frictional_config(double friction, double restitution, const dem::Box& domain) {
  dem::SystemConfig c =
      base_config(dem::ContactModel::hertz_mindlin, 0.02 * rayleigh_time(), domain);
  c.particle_particle = {restitution, friction, 0.0};
  return c;
}

// Two spheres overlapping obliquely, with relative tangential velocity and spins about all axes,
// friction on: for every step of the contact the pair forces are exact opposites and, the radii
// being equal, the torques are identical.
TEST(NewtonThirdLaw, ObliquePairForcesAreBitwiseOpposite) {
  dem::ParticleSystem system(
      frictional_config(0.5, 0.7, {{-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01}}));
  const Vec3 axis = (1 / dem::norm(Vec3{1, 0.3, 0.2})) * Vec3{1, 0.3, 0.2};
  const double distance = 2 * kRadius - 0.002 * kDiameter;
  system.add_particle({}, {0.05, 0.02, -0.03}, kRadius, kDensity, {30, -50, 80});
  system.add_particle(distance * axis, {-0.04, -0.03, 0.06}, kRadius, kDensity, {-70, 20, 10});

  int steps_in_contact = 0;
  double max_tangential_fraction = 0;
  for (int step = 0; step < 400; ++step) {
    system.advance(1);
    const dem::ParticleState a = system.particle(0), b = system.particle(1);
    if (is_zero(a.force_n)) continue;
    ++steps_in_contact;
    expect_bitwise_opposite(a.force_n, b.force_n);
    expect_bitwise_equal(a.torque_nm, b.torque_nm);
    // The forces have a tangential part (else the friction path was not exercised).
    const Vec3 separation = a.position_m - b.position_m;
    const Vec3 n = (1 / dem::norm(separation)) * separation;
    const Vec3 tangential = a.force_n - dem::dot(a.force_n, n) * n;
    max_tangential_fraction =
        std::max(max_tangential_fraction, dem::norm(tangential) / dem::norm(a.force_n));
    // The torque is that of the tangential force at the contact point: -R n x F_t (to the
    // rounding of this test's decomposition of F, a few ulps of |F|).
    const Vec3 expected_torque = -kRadius * dem::cross(n, tangential);
    EXPECT_LT(dem::norm(a.torque_nm - expected_torque), 1e-12 * kRadius * dem::norm(a.force_n));
  }
  EXPECT_GT(steps_in_contact, 10);
  EXPECT_GT(max_tangential_fraction, 0.1);
}

// Unequal radii: the torques scale with each particle's own lever, tau_i / R_i = tau_j / R_j.
TEST(NewtonThirdLaw, TorquesScaleWithEachLever) {
  dem::ParticleSystem system(
      frictional_config(0.5, 0.7, {{-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01}}));
  const double r0 = kRadius, r1 = 1.5 * kRadius;
  system.add_particle({}, {0.02, 0.05, 0}, r0, kDensity, {0, 0, 100});
  system.add_particle({r0 + r1 - 1e-6, 0, 0}, {-0.02, -0.05, 0}, r1, kDensity, {40, 0, 0});
  system.advance(5);
  const dem::ParticleState a = system.particle(0), b = system.particle(1);
  ASSERT_FALSE(is_zero(a.force_n));
  expect_bitwise_opposite(a.force_n, b.force_n);
  ASSERT_GT(dem::norm(a.torque_nm), 0);
  const Vec3 difference = (1 / r0) * a.torque_nm - (1 / r1) * b.torque_nm;
  EXPECT_LT(dem::norm(difference), 1e-14 * dem::norm(a.torque_nm) / r0);
}

struct ClusterSums {
  double force_sum_norm = 0;  // |sum F_i|
  double force_abs_sum = 0;   // sum |F_i|
  std::size_t particles_in_contact = 0;
};

ClusterSums sum_forces(const dem::ParticleSystem& s) {
  Vec3 total{};
  ClusterSums sums;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3 f = s.particle(i).force_n;
    total += f;
    sums.force_abs_sum += dem::norm(f);
    if (!is_zero(f)) ++sums.particles_in_contact;
  }
  sums.force_sum_norm = dem::norm(total);
  return sums;
}

// A dense, jittered 6 x 6 x 6 cluster with overlaps of up to ~1.5% of d, random velocities and
// spins, friction on, no walls, no gravity; once open (x, z) and once periodic along y.
void check_cluster(bool periodic_y) {
  const int side = 6;
  const double spacing = 0.99 * kDiameter;
  const double extent = side * spacing;
  dem::Box domain{{-0.01, 0, -0.01}, {0.02, periodic_y ? extent : 0.02, 0.02}};
  if (!periodic_y) domain.min_m.y = -0.01;
  dem::SystemConfig config = frictional_config(0.4, 0.5, domain);
  config.periodic_y = periodic_y;
  dem::ParticleSystem system(config);
  dem::SplitMix64 random(periodic_y ? 11 : 5);
  for (int i = 0; i < side; ++i) {
    for (int j = 0; j < side; ++j) {
      for (int k = 0; k < side; ++k) {
        const Vec3 position{(i + 0.5) * spacing + 0.005 * kDiameter * random.symmetric(),
                            (j + 0.5) * spacing + 0.005 * kDiameter * random.symmetric(),
                            (k + 0.5) * spacing + 0.005 * kDiameter * random.symmetric()};
        const Vec3 velocity{0.1 * random.symmetric(), 0.1 * random.symmetric(),
                            0.1 * random.symmetric()};
        const Vec3 spin{300 * random.symmetric(), 300 * random.symmetric(),
                        300 * random.symmetric()};
        system.add_particle(position, velocity, kRadius, kDensity, spin);
      }
    }
  }
  const Vec3 momentum_0 = total_momentum(system);
  double momentum_scale = 0;
  for (std::size_t i = 0; i < system.size(); ++i) {
    momentum_scale += system.particle(i).mass_kg * dem::norm(system.particle(i).velocity_m_s);
  }
  for (int checkpoint = 0; checkpoint < 5; ++checkpoint) {
    system.advance(checkpoint == 0 ? 1 : 50);
    const ClusterSums sums = sum_forces(system);
    EXPECT_GT(sums.particles_in_contact, system.size() * 3 / 4) << "the cluster is not dense";
    EXPECT_LT(sums.force_sum_norm, 1e-12 * sums.force_abs_sum)
        << "checkpoint " << checkpoint << ": |sum F| = " << sums.force_sum_norm
        << " N, sum |F| = " << sums.force_abs_sum << " N";
    if (checkpoint == 4) {
      std::printf("  %s cluster of %zu: %zu in contact, |sum F| / sum |F| = %.2e\n",
                  periodic_y ? "periodic" : "open", system.size(), sums.particles_in_contact,
                  sums.force_sum_norm / sums.force_abs_sum);
    }
  }
  // The third law conserves the total momentum (to the rounding of the velocity updates).
  EXPECT_LT(dem::norm(total_momentum(system) - momentum_0), 1e-12 * momentum_scale);
}

TEST(NewtonThirdLaw, DenseClusterContactForcesSumToZero) {
  check_cluster(false);
}
TEST(NewtonThirdLaw, DensePeriodicClusterContactForcesSumToZero) {
  check_cluster(true);
}

// evaluate_contact on its own, with the Hertz-Mindlin law and no rolling resistance.
using Params = dem::ContactParams<dem::HertzMindlin, dem::NoRollingResistance>;

Params hertz_params(double friction, double restitution) {
  Params p;
  p.law = dem::HertzMindlin::Params::from_material(kYoungsModulus, kPoissonRatio, restitution);
  p.friction_coefficient = friction;
  return p;
}

dem::ContactGeometry pair_geometry(const Vec3& normal, double overlap) {
  dem::ContactGeometry g;
  g.normal = normal;
  g.overlap_m = overlap;
  g.lever_i_m = kRadius;
  g.lever_j_m = kRadius;
  g.effective_radius_m = 0.5 * kRadius;
  g.effective_mass_kg = 0.5 * sphere_mass(kRadius);
  return g;
}

const Vec3 kOblique = (1 / dem::norm(Vec3{2, -1, 2})) * Vec3{2, -1, 2};

TEST(EvaluateContact, PureNormalApproachHasNoTangentialForceNorTorque) {
  const dem::ContactGeometry g = pair_geometry(kOblique, 1e-5);
  const dem::ContactMotion m{-0.3 * kOblique, 0.2 * kOblique, {}, {}};
  Vec3 spring{};
  const dem::ContactResult r = dem::evaluate_contact(g, m, hertz_params(0.5, 0.6), 1e-7, spring);
  // Elastic (4/3) E* sqrt(R*) delta^(3/2) plus the dashpot on the approach speed 0.5 m/s.
  const double elastic = 4.0 / 3.0 * effective_youngs_modulus() * std::sqrt(g.effective_radius_m) *
                         std::pow(g.overlap_m, 1.5);
  const double stiffness = 2 * effective_youngs_modulus() * std::sqrt(g.effective_radius_m * 1e-5);
  const double dashpot = 2 * std::sqrt(5.0 / 6.0) * damping_ratio(0.6) *
                         std::sqrt(stiffness * g.effective_mass_kg) * 0.5;
  EXPECT_NEAR(r.normal_force_n / (elastic + dashpot), 1.0, 1e-12);
  const Vec3 tangential = r.force_on_i - r.normal_force_n * kOblique;
  EXPECT_LT(dem::norm(tangential), 1e-15 * r.normal_force_n);
  EXPECT_LT(dem::norm(r.torque_on_i), 1e-15 * r.normal_force_n * kRadius);
  EXPECT_LT(dem::norm(r.torque_on_j), 1e-15 * r.normal_force_n * kRadius);
  EXPECT_LT(dem::norm(spring), 1e-15 * 0.5 * 1e-7);
}

// A large tangential slip: the friction force sits on the Coulomb cone, opposes the slip, and
// its torques are -R n x F_t on both particles (perpendicular to n: no twisting).
TEST(EvaluateContact, SlidingContactIsOnTheCoulombConeAgainstTheSlip) {
  const dem::ContactGeometry g = pair_geometry(kOblique, 1e-5);
  const Vec3 slip_direction = (1 / dem::norm(Vec3{1, 2, 0})) * Vec3{1, 2, 0};  // n . s = 0
  ASSERT_NEAR(dem::dot(slip_direction, kOblique), 0, 1e-15);
  const dem::ContactMotion m{0.5 * slip_direction, {}, {}, {}};
  Vec3 spring{};
  const double friction = 0.3;
  dem::ContactResult r{};
  for (int step = 0; step < 20; ++step) {
    r = dem::evaluate_contact(g, m, hertz_params(friction, 0.6), 1e-6, spring);
  }
  const Vec3 tangential = r.force_on_i - r.normal_force_n * kOblique;
  EXPECT_NEAR(dem::norm(tangential) / (friction * r.normal_force_n), 1.0, 1e-12);
  EXPECT_NEAR(dem::dot(tangential, slip_direction) / dem::norm(tangential), -1.0, 1e-12);
  const Vec3 expected_torque = -kRadius * dem::cross(kOblique, tangential);
  EXPECT_LT(dem::norm(r.torque_on_i - expected_torque), 1e-12 * dem::norm(expected_torque));
  EXPECT_LT(dem::norm(r.torque_on_j - expected_torque), 1e-12 * dem::norm(expected_torque));
  EXPECT_LT(std::abs(dem::dot(r.torque_on_i, kOblique)), 1e-12 * dem::norm(expected_torque));
}

// Spin alone makes the surfaces slide: i spinning about an axis perpendicular to n moves its
// contact point at -R omega x n, and the friction opposes that surface velocity.
TEST(EvaluateContact, SpinMakesTheSurfaceSlideAgainstFriction) {
  const Vec3 n{0, 0, 1};
  const dem::ContactGeometry g = pair_geometry(n, 1e-5);
  const Vec3 spin{0, 100, 0};
  const dem::ContactMotion m{{}, {}, spin, {}};
  Vec3 spring{};
  const dem::ContactResult r = dem::evaluate_contact(g, m, hertz_params(0.3, 0.6), 1e-6, spring);
  const Vec3 surface_velocity = -kRadius * dem::cross(spin, n);  // (-0.1, 0, 0) m/s
  const Vec3 tangential = r.force_on_i - r.normal_force_n * n;
  ASSERT_GT(dem::norm(tangential), 0);
  EXPECT_NEAR(dem::dot(tangential, surface_velocity) /
                  (dem::norm(tangential) * dem::norm(surface_velocity)),
              -1.0, 1e-12);
  // The friction torque opposes the spin.
  EXPECT_LT(dem::dot(r.torque_on_i, spin), 0);
}

// Rolling without slipping against a wall (v = R omega x n, the surface at rest): no tangential
// force and no torque, whatever the speed.
TEST(EvaluateContact, RollingWithoutSlipFeelsNoFriction) {
  const Vec3 n{0, 0, 1};
  dem::ContactGeometry g = pair_geometry(n, 1e-5);
  g.lever_j_m = 0;
  g.effective_radius_m = kRadius;
  g.effective_mass_kg = sphere_mass(kRadius);
  const Vec3 spin{0, 250, 0};
  const dem::ContactMotion m{kRadius * dem::cross(spin, n), {}, spin, {}};
  ASSERT_GT(dem::norm(m.velocity_i), 0.2);
  Vec3 spring{};
  const dem::ContactResult r = dem::evaluate_contact(g, m, hertz_params(0.3, 0.6), 1e-6, spring);
  EXPECT_EQ(r.force_on_i.x, 0);
  EXPECT_EQ(r.force_on_i.y, 0);
  EXPECT_TRUE(is_zero(r.torque_on_i));
}

// The frictionless model gives Coulomb friction's normal force at mu = 0 (to the rounding of the
// spins' part of the normal speed, which is 0 exactly) and nothing else: no tangential force,
// no torque and no spring history, whatever the slip and the spins.
TEST(EvaluateContact, FrictionlessIsTheNormalForceOfZeroFriction) {
  const dem::ContactGeometry g = pair_geometry(kOblique, 1e-5);
  const Vec3 slip = (1 / dem::norm(Vec3{1, 2, 0})) * Vec3{1, 2, 0};
  const dem::ContactMotion m{
      0.4 * slip - 0.3 * kOblique, 0.1 * kOblique, {30, -20, 10}, {0, 40, 5}};
  dem::ContactParams<dem::HertzMindlin, dem::NoRollingResistance, dem::Frictionless> frictionless;
  frictionless.law = hertz_params(0, 0.6).law;
  Vec3 coulomb_spring{}, frictionless_spring{};
  const dem::ContactResult coulomb =
      dem::evaluate_contact(g, m, hertz_params(0, 0.6), 1e-6, coulomb_spring);
  const dem::ContactResult r = dem::evaluate_contact(g, m, frictionless, 1e-6, frictionless_spring);
  ASSERT_GT(r.normal_force_n, 0);
  EXPECT_NEAR(r.normal_force_n / coulomb.normal_force_n, 1, 1e-14);
  EXPECT_LT(dem::norm(r.force_on_i - coulomb.force_on_i), 1e-14 * r.normal_force_n);
  EXPECT_LT(dem::norm(r.force_on_i - r.normal_force_n * kOblique), 1e-15 * r.normal_force_n);
  EXPECT_TRUE(is_zero(r.torque_on_i));
  EXPECT_TRUE(is_zero(r.torque_on_j));
  EXPECT_TRUE(is_zero(frictionless_spring));
}

// Sticking: a small tangential velocity for one step builds the spring k_t v_t dt and the
// dashpot c_t v_t, both against the motion (S_t = 8 G* sqrt(R* delta)).
TEST(EvaluateContact, StickingSpringAndDashpotMatchMindlin) {
  const Vec3 n{1, 0, 0};
  const dem::ContactGeometry g = pair_geometry(n, 1e-5);
  const Vec3 v_t{0, 1e-3, 0};
  const dem::ContactMotion m{v_t, {}, {}, {}};
  Vec3 spring{};
  const double dt = 1e-6, e = 0.6;
  const dem::ContactResult r = dem::evaluate_contact(g, m, hertz_params(0.5, e), dt, spring);
  const double k_t = 8 * effective_shear_modulus() * std::sqrt(g.effective_radius_m * 1e-5);
  const double c_t =
      2 * std::sqrt(5.0 / 6.0) * damping_ratio(e) * std::sqrt(k_t * g.effective_mass_kg);
  EXPECT_NEAR(spring.y / (v_t.y * dt), 1.0, 1e-15);
  EXPECT_NEAR(r.force_on_i.y / (-(k_t * dt + c_t) * v_t.y), 1.0, 1e-12);
  EXPECT_EQ(r.force_on_i.z, 0);
}

// The linear law: F_n = k_n delta + c_n v_n with c_n = 2 zeta sqrt(m* k_n), k_t = (2/7) k_n,
// c_t = 2 zeta sqrt(m* k_t) (docs/physics.md, Contact).
TEST(EvaluateContact, LinearLawMatchesSpringDashpot) {
  const double e = 0.5, m_star = 0.5 * sphere_mass(kRadius), overlap = 2e-5;
  const auto law = dem::LinearSpringDashpot::Params::from_material(kLinearStiffness, e);
  const dem::ContactStiffness k =
      dem::LinearSpringDashpot::evaluate(law, overlap, 0.5 * kRadius, m_star);
  const double zeta = damping_ratio(e);
  EXPECT_NEAR(k.normal_elastic_force_n / (kLinearStiffness * overlap), 1.0, 1e-15);
  EXPECT_NEAR(k.normal_damping_n_s_m / (2 * zeta * std::sqrt(m_star * kLinearStiffness)), 1.0,
              1e-15);
  EXPECT_NEAR(k.tangential_stiffness_n_m / (2.0 / 7.0 * kLinearStiffness), 1.0, 1e-15);
  EXPECT_NEAR(
      k.tangential_damping_n_s_m / (2 * zeta * std::sqrt(m_star * 2.0 / 7.0 * kLinearStiffness)),
      1.0, 1e-15);
}

}  // namespace
