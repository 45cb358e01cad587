// Pendular liquid bridges in the engine (docs/physics.md, Wet cohesion), checked against the
// specification's formulas typed in again in wet_support.hpp.
//
// Reference material of verification_support.hpp (Hertz, d = 2 mm, rho = 2500 kg/m^3,
// E = 100 MPa), water: gamma = 0.072 N/m, V/R^3 = 0.04 (V^(1/3) = 0.342 mm = h_rupture at
// beta = 0), eta = 1e-3 Pa s where viscous, h_min = d/100. No gravity unless stated.
//
// Most tests drive the particles kinematically: before each step, impose_velocity() sets the
// velocity so that after the integrator's first half kick the particle moves at exactly the
// prescribed velocity, and the force kernel sees that velocity. The engine's force at the end of
// the step is then a function of known positions and velocities, and is compared with the law
// evaluated in the test. The gap the test computes from the positions is the engine's own gap
// to the last bit (|x1 - x0| - 2R for a pair on the x axis, z - R above a floor), so the only
// differences are the few ulps of exp(A h/R) e^B versus exp(A h/R + B): 1e-9 relative is a
// wide margin that any wrong coefficient, radius, sign or missing term would break by far.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "dem/laws/lip_bridge.hpp"
#include "verification_support.hpp"
#include "wet_support.hpp"

namespace {

using namespace verification;
using namespace verification::wet;

constexpr double kPi = std::numbers::pi;
constexpr double kInitialOverlap = 1e-9;  // m: touching, so that the bridge forms (h < 0)

double time_step() {
  return 0.1 * rayleigh_time();
}  // 2.7 us

dem::Box open_box() {
  return {{-0.02, -0.02, -0.02}, {0.02, 0.02, 0.02}};
}

enum class Geometry { pair, wall };

std::string geometry_name(Geometry g) {
  return g == Geometry::pair ? "Pair" : "Wall";
}

// A pair on the x axis touching at the origin (particle 0 at -x), or one sphere on the floor
// z = 0, each overlapping by kInitialOverlap.
dem::ParticleSystem touching_system(Geometry g, const dem::SystemConfig& base) {
  dem::SystemConfig config = base;
  if (g == Geometry::wall) config.segment_walls = {floor_wall()};
  dem::ParticleSystem s(config);
  if (g == Geometry::pair) {
    s.add_particle({-(kRadius - 0.5 * kInitialOverlap), 0, 0}, {}, kRadius, kDensity);
    s.add_particle({+(kRadius - 0.5 * kInitialOverlap), 0, 0}, {}, kRadius, kDensity);
  } else {
    s.add_particle({0, 0, kRadius - kInitialOverlap}, {}, kRadius, kDensity);
  }
  return s;
}

// The surface gap, computed as the engine computes it.
double gap_of(Geometry g, const dem::ParticleSystem& s) {
  if (g == Geometry::pair)
    return std::abs(s.particle(0).position_m.x - s.particle(1).position_m.x) - 2 * kRadius;
  return s.particle(0).position_m.z - kRadius;
}

// Imposes a normal relative speed (> 0 separating): +-speed/2 along x for a pair, speed along z
// for the sphere on the floor.
void impose_normal_speed(Geometry g, dem::ParticleSystem& s, double speed) {
  if (g == Geometry::pair) {
    impose_velocity(s, 0, {-0.5 * speed, 0, 0});
    impose_velocity(s, 1, {+0.5 * speed, 0, 0});
  } else {
    impose_velocity(s, 0, {0, 0, speed});
  }
}

// The force on particle 0 along the normal n (from particle 1, or from the wall, to particle 0).
double normal_force_of(Geometry g, const dem::ParticleSystem& s) {
  return g == Geometry::pair ? -s.particle(0).force_n.x : s.particle(0).force_n.z;
}

// Mikami's radius (2R* = R for the pair, R for the wall), the squeeze film's R*, coefficients.
double bridge_radius(Geometry) {
  return kRadius;
}
double effective_radius(Geometry g) {
  return g == Geometry::pair ? 0.5 * kRadius : kRadius;
}
Mikami coefficients(Geometry g) {
  return g == Geometry::pair ? sphere_sphere() : sphere_wall();
}

// ---------------------------------------------------------------------------------------------
// 1. Touching surfaces pulled apart at constant speed: the force follows the law at the current
// gap (plus the squeeze film when viscous) while the bridge lives, the bridge counts 1 until the
// gap exceeds h_rupture, then the force is exactly 0.

struct PullCase {
  Geometry geometry;
  double viscosity;
};

class WetPullApart : public ::testing::TestWithParam<PullCase> {};

TEST_P(WetPullApart, ForceFollowsTheLawUntilRupture) {
  const auto [g, eta] = GetParam();
  const double dt = time_step();
  dem::ParticleSystem s = touching_system(g, wet_config(dt, open_box(), kSurfaceTension, eta));
  s.advance(0);
  ASSERT_EQ(s.bridge_count(), 1) << "no bridge formed between touching surfaces";

  const double speed = 1e-3;  // relative (the pair: +-0.5 mm/s each), m/s
  const double step_gap = speed * dt;
  const double h_r = rupture_distance();
  const Mikami k = coefficients(g);
  double last_bridged_gap = -1, first_free_gap = -1, worst = 0;
  std::int64_t compared = 0;
  for (std::int64_t step = 0; step < 1000000; ++step) {
    impose_normal_speed(g, s, speed);
    s.advance(1);
    const double gap = gap_of(g, s);
    const dem::ParticleState a = s.particle(0);
    // Along the line of centres only; the pair's forces are opposite.
    if (g == Geometry::pair) {
      ASSERT_EQ(a.force_n.x, -s.particle(1).force_n.x);
      ASSERT_EQ(a.force_n.y, 0);
      ASSERT_EQ(a.force_n.z, 0);
    } else {
      ASSERT_EQ(a.force_n.x, 0);
      ASSERT_EQ(a.force_n.y, 0);
    }
    if (gap <= 0) continue;  // still in Hertz contact (the first step only)
    if (gap <= h_r) {
      ASSERT_EQ(s.bridge_count(), 1) << "gap " << gap << " <= h_rupture " << h_r;
      const double expected = -bridge_force(k, kSurfaceTension, gap, bridge_radius(g)) +
                              squeeze_force(eta, effective_radius(g), speed, gap);
      const double measured = normal_force_of(g, s);
      worst = std::max(worst, relative_error(measured, expected));
      ASSERT_NEAR(measured / expected, 1, 1e-9) << "gap " << gap;
      ++compared;
      last_bridged_gap = gap;
    } else {
      if (first_free_gap < 0) first_free_gap = gap;
      ASSERT_EQ(s.bridge_count(), 0) << "gap " << gap << " > h_rupture " << h_r;
      ASSERT_TRUE(is_zero(a.force_n)) << "gap " << gap;
      if (g == Geometry::pair) {
        ASSERT_TRUE(is_zero(s.particle(1).force_n));
      }
      if (gap > h_r + 1000 * step_gap) break;
    }
  }
  std::printf(
      "[ pull     ] %s eta=%g: %lld samples, worst relative error %.2e, rupture between "
      "%.9g and %.9g mm (h_r = %.9g mm), %lld rebuilds\n",
      geometry_name(g).c_str(), eta, static_cast<long long>(compared), worst,
      1e3 * last_bridged_gap, 1e3 * first_free_gap, 1e3 * h_r,
      static_cast<long long>(s.neighbor_rebuilds()));
  EXPECT_GT(compared, 1000);
  // The bridge snaps within one step's gap of h_rupture.
  EXPECT_LE(last_bridged_gap, h_r);
  EXPECT_GT(last_bridged_gap, h_r - 1.000001 * step_gap);
  EXPECT_GT(first_free_gap, h_r);
  EXPECT_LT(first_free_gap, h_r + 1.000001 * step_gap);
  // Each particle moved ~0.17 mm (the pair) or 0.34 mm (the wall's sphere), more than half the
  // 0.2 mm skin: the list was rebuilt during the pull (beyond the initial build) and the bridge
  // state was carried over.
  EXPECT_GE(s.neighbor_rebuilds(), g == Geometry::pair ? 2 : 3);
}

INSTANTIATE_TEST_SUITE_P(, WetPullApart,
                         ::testing::Values(PullCase{Geometry::pair, 0},
                                           PullCase{Geometry::pair, kViscosity},
                                           PullCase{Geometry::wall, 0},
                                           PullCase{Geometry::wall, kViscosity}),
                         [](const ::testing::TestParamInfo<PullCase>& info) {
                           return geometry_name(info.param.geometry) +
                                  (info.param.viscosity > 0 ? "Viscous" : "Inviscid");
                         });

// docs/physics.md, Wet cohesion: a bridge forms when two surfaces touch, h <= 0. Surfaces placed at
// exactly the touching distance (h = 0 to the last bit: centres at +-R, or z = R above the floor)
// must form one, and it must then hold as they are pulled apart.
TEST(WetContact, BridgeFormsAtExactlyTouchingDistance) {
  for (Geometry g : {Geometry::pair, Geometry::wall}) {
    dem::SystemConfig config = wet_config(time_step(), open_box());
    if (g == Geometry::wall) config.segment_walls = {floor_wall()};
    dem::ParticleSystem s(config);
    if (g == Geometry::pair) {
      s.add_particle({-kRadius, 0, 0}, {}, kRadius, kDensity);
      s.add_particle({+kRadius, 0, 0}, {}, kRadius, kDensity);
    } else {
      s.add_particle({0, 0, kRadius}, {}, kRadius, kDensity);
    }
    ASSERT_EQ(gap_of(g, s), 0);
    s.advance(0);
    EXPECT_EQ(s.bridge_count(), 1)
        << geometry_name(g) << ": h = 0 must form a bridge (the specification: h <= 0)";
    EXPECT_NEAR(std::abs(normal_force_of(g, s)),
                bridge_force(coefficients(g), kSurfaceTension, 0, bridge_radius(g)),
                1e-9 * bridge_force(coefficients(g), kSurfaceTension, 0, bridge_radius(g)))
        << geometry_name(g);
  }
}

// Unequal spheres (R1 = 1 mm, R2 = 0.6 mm): Mikami's law at R = 2R* = 0.75 mm (with V* still
// evaluated at the reference radius, as configured), the squeeze film at R* = 0.375 mm.
TEST(WetContact, UnequalPairUsesTwiceTheEffectiveRadius) {
  const double r1 = kRadius, r2 = 0.6 * kRadius;
  const double r_star = r1 * r2 / (r1 + r2);
  const double dt = time_step();
  dem::ParticleSystem s(wet_config(dt, open_box(), kSurfaceTension, kViscosity));
  s.add_particle({-(r1 - 0.5 * kInitialOverlap), 0, 0}, {}, r1, kDensity);
  s.add_particle({+(r2 - 0.5 * kInitialOverlap), 0, 0}, {}, r2, kDensity);
  s.advance(0);
  ASSERT_EQ(s.bridge_count(), 1);
  const double speed = 0.01, h_r = rupture_distance();
  std::int64_t compared = 0;
  for (int step = 0; step < 1000000; ++step) {
    impose_velocity(s, 0, {-0.5 * speed, 0, 0});
    impose_velocity(s, 1, {+0.5 * speed, 0, 0});
    s.advance(1);
    const double gap = (s.particle(1).position_m.x - s.particle(0).position_m.x) - (r1 + r2);
    if (gap <= 0) continue;
    if (gap > h_r) {
      EXPECT_EQ(s.bridge_count(), 0);
      break;
    }
    ASSERT_EQ(s.bridge_count(), 1);
    const double expected = -bridge_force(sphere_sphere(), kSurfaceTension, gap, 2 * r_star) +
                            squeeze_force(kViscosity, r_star, speed, gap);
    ASSERT_NEAR(-s.particle(0).force_n.x / expected, 1, 1e-9) << "gap " << gap;
    ASSERT_EQ(s.particle(0).force_n.x, -s.particle(1).force_n.x);
    ++compared;
  }
  EXPECT_GT(compared, 1000);
}

// A sphere in the corner of the floor z = 0 and a side wall x = 0, touching both: two wall
// bridges, each along its own normal.
TEST(WetContact, SphereInACornerHasTwoWallBridges) {
  dem::SystemConfig config = wet_config(time_step(), open_box());
  config.segment_walls = {floor_wall(), {0, 0.1, 0, 0}};  // the side wall's normal +x
  dem::ParticleSystem s(config);
  s.add_particle({kRadius - kInitialOverlap, 0, kRadius - kInitialOverlap}, {}, kRadius, kDensity);
  s.advance(0);
  EXPECT_EQ(s.bridge_count(), 2);
  const double speed = 0.01, h_r = rupture_distance();
  // Pull away along the diagonal; both gaps stay equal.
  for (int step = 0; step < 1000000; ++step) {
    impose_velocity(s, 0, {speed, 0, speed});
    s.advance(1);
    const dem::ParticleState p = s.particle(0);
    const double gap = p.position_m.z - kRadius;
    if (gap <= 0) continue;
    if (gap > h_r) {
      EXPECT_EQ(s.bridge_count(), 0);
      EXPECT_TRUE(is_zero(p.force_n));
      break;
    }
    ASSERT_EQ(s.bridge_count(), 2) << "gap " << gap;
    const double expected = -bridge_force(sphere_wall(), kSurfaceTension, gap, kRadius);
    ASSERT_NEAR(p.force_n.z / expected, 1, 1e-9) << "gap " << gap;
    ASSERT_NEAR(p.force_n.x / expected, 1, 1e-9) << "gap " << gap;
  }
}

// Removing a particle (the sink) renumbers the others: a live bridge of the renumbered pair must
// be carried over with it.
TEST(WetContact, BridgeSurvivesRenumberingWhenAParticleLeaves) {
  dem::SystemConfig config = wet_config(time_step(), open_box());
  config.sink_z_m = -0.005;
  dem::ParticleSystem s(config);
  s.add_particle({0.005, 0, -0.004}, {0, 0, -1}, kRadius, kDensity);  // id 0: leaves after ~1 ms
  s.add_particle({-(kRadius - 0.5 * kInitialOverlap), 0, 0}, {}, kRadius, kDensity);  // id 1
  s.add_particle({+(kRadius - 0.5 * kInitialOverlap), 0, 0}, {}, kRadius, kDensity);  // id 2
  s.advance(0);
  ASSERT_EQ(s.bridge_count(), 1);
  const double speed = 0.02, h_r = rupture_distance();
  bool removed = false;
  std::int64_t compared_after = 0;
  for (int step = 0; step < 100000; ++step) {
    const std::size_t first = s.size() == 3 ? 1 : 0;
    if (s.size() == 3) impose_velocity(s, 0, {0, 0, -1});
    impose_velocity(s, first, {-0.5 * speed, 0, 0});
    impose_velocity(s, first + 1, {+0.5 * speed, 0, 0});
    s.advance(1);
    if (s.size() == 2) removed = true;
    const std::size_t a = s.size() == 3 ? 1 : 0;
    ASSERT_EQ(s.particle(a).id, 1);
    const double gap = (s.particle(a + 1).position_m.x - s.particle(a).position_m.x) - 2 * kRadius;
    if (gap <= 0) continue;
    if (gap > 0.9 * h_r) break;
    ASSERT_EQ(s.bridge_count(), 1)
        << "gap " << gap << (removed ? " after" : " before") << " the removal";
    ASSERT_NEAR(
        -s.particle(a).force_n.x / -bridge_force(sphere_sphere(), kSurfaceTension, gap, kRadius), 1,
        1e-9);
    if (removed) ++compared_after;
  }
  EXPECT_TRUE(removed);
  EXPECT_GT(compared_after, 100);
}

// ---------------------------------------------------------------------------------------------
// 2. Hysteresis: surfaces that have not touched feel nothing, inside the rupture distance too;
// after a rupture, coming back within h_rupture does not restore the bridge; touching does.

TEST(WetHysteresis, NoBridgeWithoutContact) {
  const double dt = time_step();
  const double h_r = rupture_distance();
  for (Geometry g : {Geometry::pair, Geometry::wall}) {
    dem::SystemConfig config = wet_config(dt, open_box(), kSurfaceTension, kViscosity);
    if (g == Geometry::wall) config.segment_walls = {floor_wall()};
    dem::ParticleSystem s(config);
    const double start_gap = 0.9 * h_r;
    if (g == Geometry::pair) {
      s.add_particle({-(kRadius + 0.5 * start_gap), 0, 0}, {}, kRadius, kDensity);
      s.add_particle({+(kRadius + 0.5 * start_gap), 0, 0}, {}, kRadius, kDensity);
    } else {
      s.add_particle({0, 0, kRadius + start_gap}, {}, kRadius, kDensity);
    }
    // At rest at 0.9 h_r.
    for (int step = 0; step < 200; ++step) {
      s.advance(1);
      ASSERT_EQ(s.bridge_count(), 0) << geometry_name(g);
      ASSERT_TRUE(is_zero(s.particle(0).force_n)) << geometry_name(g);
    }
    // Approaching to 0.1 h_r, never touching.
    const double speed = 5e-3;
    while (gap_of(g, s) > 0.1 * h_r) {
      impose_normal_speed(g, s, -speed);
      s.advance(1);
      ASSERT_EQ(s.bridge_count(), 0) << geometry_name(g) << " gap " << gap_of(g, s);
      ASSERT_TRUE(is_zero(s.particle(0).force_n)) << geometry_name(g) << " gap " << gap_of(g, s);
    }
    // Separating again from 0.1 h_r to 0.5 h_r.
    while (gap_of(g, s) < 0.5 * h_r) {
      impose_normal_speed(g, s, speed);
      s.advance(1);
      ASSERT_EQ(s.bridge_count(), 0) << geometry_name(g);
      ASSERT_TRUE(is_zero(s.particle(0).force_n)) << geometry_name(g);
    }
  }
}

TEST(WetHysteresis, RupturedBridgeReformsOnlyOnContact) {
  const double dt = time_step();
  const double h_r = rupture_distance();
  for (Geometry g : {Geometry::pair, Geometry::wall}) {
    dem::ParticleSystem s = touching_system(g, wet_config(dt, open_box()));
    const double speed = 0.02;
    // Pull to 1.1 h_r: ruptured.
    while (gap_of(g, s) < 1.1 * h_r) {
      impose_normal_speed(g, s, speed);
      s.advance(1);
    }
    ASSERT_EQ(s.bridge_count(), 0) << geometry_name(g);
    // Back to 0.5 h_r, then 0.01 h_r: no bridge, no force.
    while (gap_of(g, s) > 0.01 * h_r) {
      impose_normal_speed(g, s, -speed);
      s.advance(1);
      ASSERT_EQ(s.bridge_count(), 0) << geometry_name(g) << " gap " << gap_of(g, s);
      ASSERT_TRUE(is_zero(s.particle(0).force_n)) << geometry_name(g) << " gap " << gap_of(g, s);
    }
    // Until the surfaces overlap: the bridge is back at the first step in contact.
    while (gap_of(g, s) >= 0) {
      impose_normal_speed(g, s, -speed);
      s.advance(1);
    }
    EXPECT_EQ(s.bridge_count(), 1) << geometry_name(g);
    // And it holds when they part again.
    impose_normal_speed(g, s, speed);
    s.advance(1);
    for (int step = 0; step < 100 && gap_of(g, s) <= 0; ++step) {
      impose_normal_speed(g, s, speed);
      s.advance(1);
    }
    ASSERT_GT(gap_of(g, s), 0);
    EXPECT_EQ(s.bridge_count(), 1) << geometry_name(g);
    EXPECT_NEAR(normal_force_of(g, s) /
                    -bridge_force(coefficients(g), kSurfaceTension, gap_of(g, s), bridge_radius(g)),
                1, 1e-9)
        << geometry_name(g);
  }
}

// ---------------------------------------------------------------------------------------------
// 3. A sphere hanging under a ceiling z = H (gravity on), starting in contact at rest. The wall
// bridge at contact pulls with F_w(0) = pi gamma R (exp(B_w) + C_w); gamma is chosen from that
// formula as a multiple of the weight m g. Above it the sphere stays, pressed into the ceiling to
// the Hertz overlap of F_w(0) - m g; below it the sphere falls and the bridge snaps at h_r.

constexpr double kCeiling = 0.01;  // m

double gamma_for_force_over_weight(double ratio) {
  const Mikami k = sphere_wall();
  return ratio * sphere_mass(kRadius) * kGravity / (kPi * kRadius * (std::exp(k.b) + k.c));
}

struct Hanging {
  dem::ParticleSystem system;
  double gamma;
};

Hanging hanging_sphere(double gamma) {
  dem::SystemConfig config =
      wet_config(time_step(), {{-0.01, -0.01, -0.01}, {0.01, 0.01, 0.012}}, gamma);
  config.gravity_m_s2 = kGravity;
  config.particle_wall.restitution = 0.3;  // damped, so that an attached sphere settles
  config.segment_walls = {{0.1, kCeiling, -0.1, kCeiling}};  // normal -z
  dem::ParticleSystem s(config);
  s.add_particle({0, 0, kCeiling - kRadius + kInitialOverlap}, {}, kRadius, kDensity);
  return {std::move(s), gamma};
}

double ceiling_gap(const dem::ParticleSystem& s) {
  return kCeiling - s.particle(0).position_m.z - kRadius;
}

void expect_attached(double gamma) {
  Hanging h = hanging_sphere(gamma);
  dem::ParticleSystem& s = h.system;
  s.advance(0);
  ASSERT_EQ(s.bridge_count(), 1);
  const double weight = sphere_mass(kRadius) * kGravity;
  const double pull = bridge_force(sphere_wall(), gamma, 0, kRadius);
  const auto steps = static_cast<std::int64_t>(0.2 / time_step());
  double max_gap = -1;
  for (std::int64_t k = 0; k < steps; ++k) {
    s.advance(1);
    max_gap = std::max(max_gap, ceiling_gap(s));
    ASSERT_EQ(s.bridge_count(), 1) << "step " << k;
  }
  // Settled against the ceiling: the Hertz force balances F_w(0) - m g,
  // (4/3) E* sqrt(R) delta^(3/2) = F_w(0) - m g, and the contact+bridge force balances gravity.
  // After 0.2 s (~500 periods of the contact oscillation, damped with e = 0.3) the residual
  // motion is far below 1e-6 of the equilibrium.
  const double overlap = -ceiling_gap(s);
  const double expected_overlap = std::pow(
      (pull - weight) / (4.0 / 3.0 * effective_youngs_modulus() * std::sqrt(kRadius)), 2.0 / 3.0);
  std::printf(
      "[ ceiling  ] gamma = %.5g N/m, F_w(0)/mg = %.4f: attached, overlap %.6g m (Hertz "
      "equilibrium %.6g m), largest gap %.3g m\n",
      gamma, pull / weight, overlap, expected_overlap, max_gap);
  EXPECT_NEAR(overlap / expected_overlap, 1, 1e-6);
  EXPECT_NEAR(s.particle(0).force_n.z / weight, 1, 1e-6);
  EXPECT_LT(max_gap, 0.01 * rupture_distance());
}

TEST(WetCeiling, WaterBridgeHoldsTheSphere) {
  expect_attached(kSurfaceTension);
}

TEST(WetCeiling, HoldsWhenContactForceIs125PercentOfWeight) {
  expect_attached(gamma_for_force_over_weight(1.25));
}

TEST(WetCeiling, FallsWhenContactForceIs80PercentOfWeight) {
  const double gamma = gamma_for_force_over_weight(0.8);
  Hanging h = hanging_sphere(gamma);
  dem::ParticleSystem& s = h.system;
  s.advance(0);
  ASSERT_EQ(s.bridge_count(), 1);
  const double h_r = rupture_distance();
  const double mass = sphere_mass(kRadius);
  const auto max_steps = static_cast<std::int64_t>(0.2 / time_step());
  double last_bridged_gap = -1, kinetic_at_last = 0;
  bool ruptured = false;
  for (std::int64_t k = 0; k < max_steps && ceiling_gap(s) < 3 * h_r; ++k) {
    s.advance(1);
    const double gap = ceiling_gap(s);
    if (gap <= h_r) {
      ASSERT_FALSE(ruptured) << "the bridge came back";
      ASSERT_EQ(s.bridge_count(), 1) << "gap " << gap;
      last_bridged_gap = gap;
      kinetic_at_last = 0.5 * mass * s.particle(0).velocity_m_s.z * s.particle(0).velocity_m_s.z;
    } else {
      ruptured = true;
      ASSERT_EQ(s.bridge_count(), 0) << "gap " << gap;
      ASSERT_TRUE(is_zero(s.particle(0).force_n)) << "gap " << gap;
    }
  }
  EXPECT_TRUE(ruptured);
  EXPECT_GT(ceiling_gap(s), 3 * h_r);
  EXPECT_EQ(s.bridge_count(), 0);
  // Energy up to the last step with the bridge: (1/2) m v^2 = m g h - W_w(h), W_w the bridge's
  // work from 0 to h (Hertz energy of the 1 nm start overlap ~1e-22 J). Velocity Verlet's energy
  // error is O((omega dt)^2) with omega = sqrt(|dF/dh|/m) ~ 300 rad/s, i.e. ~1e-6: 1e-4 is wide.
  const double expected_kinetic = mass * kGravity * last_bridged_gap -
                                  bridge_work(sphere_wall(), gamma, last_bridged_gap, kRadius);
  std::printf(
      "[ ceiling  ] gamma = %.5g N/m, F_w(0)/mg = 0.8: fell, kinetic energy at gap %.6g m: "
      "%.6g J (expected %.6g J)\n",
      gamma, last_bridged_gap, kinetic_at_last, expected_kinetic);
  EXPECT_NEAR(kinetic_at_last / expected_kinetic, 1, 1e-4);
}

// The floor's underside holds no liquid bridge (dem/src/walls.hpp): a wet sphere released
// touching the floor from below (h = 0, where a bridge forms on the bin's side), as one that has
// left through the outlet and drifted under the floor, falls freely. Velocity Verlet is exact for
// a constant force, so the fall is z0 - g t^2 / 2 to rounding. On solver 0.2.1 such a sphere hung
// there, held by about 7 times its weight (docs/stability.md, finding 5).
TEST(WetFloorUnderside, SphereTouchingTheUndersideFallsFreely) {
  dem::SystemConfig config = wet_config(time_step(), open_box());
  config.gravity_m_s2 = kGravity;
  config.segment_walls = {floor_wall()};
  dem::ParticleSystem s(config);
  const double z0 = -kRadius;
  s.add_particle({0, 0, z0}, {}, kRadius, kDensity);
  s.advance(0);
  EXPECT_EQ(s.bridge_count(), 0);
  const auto steps = static_cast<std::int64_t>(0.01 / time_step());
  for (std::int64_t k = 0; k < steps; ++k) {
    s.advance(1);
    ASSERT_EQ(s.bridge_count(), 0) << "step " << k;
  }
  const double t = static_cast<double>(steps) * time_step();
  EXPECT_NEAR(s.particle(0).position_m.z, z0 - 0.5 * kGravity * t * t, 1e-12);
}

// The underside still repels: a wet sphere thrown up at it at 0.5 m/s bounces back down and never
// reaches into it by more than the Hertz overlap of that impact (about 1% of d here; a centre
// that crossed the floor would be 100%). The first fix of finding 5 (commit 6941ab0) gave walls no
// back face at all: a particle could rise into the floor from below and was then thrown up
// through it (docs/stability.md, finding 6).
TEST(WetFloorUnderside, SphereThrownAtTheUndersideBouncesBack) {
  dem::SystemConfig config = wet_config(time_step(), open_box());
  config.segment_walls = {floor_wall()};
  dem::ParticleSystem s(config);
  const double speed = 0.5;
  s.add_particle({0, 0, -kRadius - 1e-5}, {0, 0, speed}, kRadius, kDensity);
  double deepest = 0;
  const auto steps = static_cast<std::int64_t>(0.005 / time_step());
  for (std::int64_t k = 0; k < steps; ++k) {
    s.advance(1);
    deepest = std::max(deepest, s.particle(0).position_m.z + kRadius);
    ASSERT_EQ(s.bridge_count(), 0) << "step " << k;
  }
  EXPECT_GT(deepest, 0);  // it did reach the floor
  EXPECT_LT(deepest, 0.02 * kDiameter);
  EXPECT_LT(s.particle(0).velocity_m_s.z, -0.5 * speed);
}

// From below, the floor's end (the outlet's rim) is still there: a sphere touching the rim from
// underneath, centre straight below the end, forms a bridge with it and feels the sphere-wall
// attraction F_w(0) upwards, towards the rim.
TEST(WetFloorUnderside, SphereTouchingTheRimFromBelowBridgesToIt) {
  dem::SystemConfig config = wet_config(time_step(), open_box());
  config.segment_walls = {{-0.1, 0, 0, 0}};  // a floor z = 0 ending at the rim x = 0
  dem::ParticleSystem s(config);
  s.add_particle({0, 0, -(kRadius - kInitialOverlap)}, {}, kRadius, kDensity);
  s.advance(0);
  ASSERT_EQ(s.bridge_count(), 1);
  // F_w(0) less the 1 nm overlap's Hertz repulsion (4/3) E* sqrt(R) delta^(3/2), which is 1e-4
  // of it; at rest, no damping.
  const double pull = bridge_force(sphere_wall(), kSurfaceTension, 0, kRadius);
  const double repulsion =
      4.0 / 3.0 * effective_youngs_modulus() * std::sqrt(kRadius) * std::pow(kInitialOverlap, 1.5);
  EXPECT_NEAR(s.particle(0).force_n.z / (pull - repulsion), 1, 1e-9);
  EXPECT_EQ(s.particle(0).force_n.x, 0);
}

// A rounded lip of radius rho holds the plane's bridge times sqrt(rho / (R + rho)) (Derjaguin,
// laws/lip_bridge.hpp), here rho = R / 3, a factor of 1/2 exactly; a sharp lip holds none, and the
// contact's repulsion alone is left. The face beside the lip bridges as a plane whatever the lip.
TEST(WetFloorUnderside, ALipBridgesByItsCurvatureAndASharpLipNotAtAll) {
  const double pull = bridge_force(sphere_wall(), kSurfaceTension, 0, kRadius);
  const double repulsion =
      4.0 / 3.0 * effective_youngs_modulus() * std::sqrt(kRadius) * std::pow(kInitialOverlap, 1.5);
  const double lip_radius = kRadius / 3;
  EXPECT_DOUBLE_EQ(dem::lip_bridge_factor(kRadius, 1 / lip_radius), 0.5);
  for (const double curvature : {1 / lip_radius, std::numeric_limits<double>::infinity()}) {
    dem::SystemConfig config = wet_config(time_step(), open_box());
    config.segment_walls = {{-0.1, 0, 0, 0, 0, curvature}};  // the rim x = 0 is the lip
    dem::ParticleSystem s(config);
    s.add_particle({0, 0, -(kRadius - kInitialOverlap)}, {}, kRadius, kDensity);
    s.add_particle({-0.05, 0, kRadius - kInitialOverlap}, {}, kRadius, kDensity);  // on the face
    s.advance(0);
    const bool sharp = std::isinf(curvature);
    EXPECT_EQ(s.bridge_count(), sharp ? 1 : 2) << curvature;
    const double lip_pull = sharp ? 0 : 0.5 * pull;
    EXPECT_NEAR(s.particle(0).force_n.z / (lip_pull - repulsion), 1, 1e-9) << curvature;
    EXPECT_NEAR(s.particle(1).force_n.z / (repulsion - pull), 1, 1e-9) << curvature;
  }
}

// ---------------------------------------------------------------------------------------------
// 4. Viscous work. Touching surfaces with a bridge are separated at a constant imposed normal
// speed v to 0.8 h_r and brought back to 0.25 h_min (the bridge lives all along, never touching
// again). From the engine's normal force F_n on particle 0 the test removes the bridge part
// (-F_lb(h), known at each gap) to get the squeeze-film force F_vf, and sums its power F_vf v
// with the trapezoid rule over each leg. That work is compared (a) with the trapezoid of
// -6 pi eta R*^2 v^2 / max(h, h_min) on the same samples (pointwise identity; the subtraction of
// F_lb ~ 1e3 F_vf costs ~3 digits of 1e-16, so 1e-9), and (b) with the exact integral
// -6 pi eta R*^2 |v| int dh / max(h, h_min) over the leg: the trapezoid error of 1/h on steps
// dh = v dt is (dh^2/12) |f'| at the ends plus a kink term < dh^2 / (4 h_min^2) at h_min,
// relative to an integral > 1, so (dh/h_min)^2 ~ 2e-6 is a bound.

class WetViscousWork : public ::testing::TestWithParam<Geometry> {};

TEST_P(WetViscousWork, SqueezeFilmWorkMatchesLubricationIntegral) {
  const Geometry g = GetParam();
  const double dt = time_step();
  dem::ParticleSystem s =
      touching_system(g, wet_config(dt, open_box(), kSurfaceTension, kViscosity));
  s.advance(0);
  ASSERT_EQ(s.bridge_count(), 1);
  const double speed = 0.01;  // relative normal speed, m/s
  const double h_r = rupture_distance();
  const double r_star = effective_radius(g);
  const Mikami k = coefficients(g);

  struct Leg {
    std::vector<double> gap, power_engine, power_law;
    double v = 0;
  };
  Leg legs[2];
  legs[0].v = speed;
  legs[1].v = -speed;
  for (Leg& leg : legs) {
    for (int step = 0; step < 1000000; ++step) {
      impose_normal_speed(g, s, leg.v);
      s.advance(1);
      const double gap = gap_of(g, s);
      if (gap <= 0) continue;  // Hertz contact at the start
      ASSERT_EQ(s.bridge_count(), 1) << "gap " << gap;
      const double film =
          normal_force_of(g, s) + bridge_force(k, kSurfaceTension, gap, bridge_radius(g));
      leg.gap.push_back(gap);
      leg.power_engine.push_back(film * leg.v);
      leg.power_law.push_back(squeeze_force(kViscosity, r_star, leg.v, gap) * leg.v);
      ASSERT_NEAR(leg.power_engine.back() / leg.power_law.back(), 1, 1e-9) << "gap " << gap;
      if (leg.v > 0 ? gap >= 0.8 * h_r : gap <= 0.25 * kMinGap) break;
    }
  }
  const double step_gap = speed * dt;
  const double quadrature_bound = (step_gap / kMinGap) * (step_gap / kMinGap);
  double total_engine = 0;
  for (const Leg& leg : legs) {
    double engine = 0, law = 0;
    for (std::size_t i = 1; i < leg.gap.size(); ++i) {
      engine += 0.5 * (leg.power_engine[i - 1] + leg.power_engine[i]) * dt;
      law += 0.5 * (leg.power_law[i - 1] + leg.power_law[i]) * dt;
    }
    // dt = dh / v: int F v dt = -6 pi eta R*^2 |v| int dh / max(h, h_min).
    const double exact = -6 * kPi * kViscosity * r_star * r_star * std::abs(leg.v) *
                         std::abs(inverse_gap_integral(leg.gap.front(), leg.gap.back()));
    std::printf(
        "[ viscous  ] %s %s from %.4g to %.4g mm: engine %.9e J, law %.9e J, exact %.9e J "
        "(rel. %.2e, bound %.1e)\n",
        geometry_name(g).c_str(), leg.v > 0 ? "separating" : "approaching", 1e3 * leg.gap.front(),
        1e3 * leg.gap.back(), engine, law, exact, relative_error(engine, exact), quadrature_bound);
    EXPECT_LT(engine, 0);  // the film dissipates on both legs
    EXPECT_NEAR(engine / law, 1, 1e-9);
    EXPECT_NEAR(engine / exact, 1, quadrature_bound);
    total_engine += engine;
  }
  EXPECT_LT(legs[1].gap.back(), kMinGap);  // the floored part of the film was exercised
}

INSTANTIATE_TEST_SUITE_P(, WetViscousWork, ::testing::Values(Geometry::pair, Geometry::wall),
                         [](const ::testing::TestParamInfo<Geometry>& info) {
                           return geometry_name(info.param);
                         });

// ---------------------------------------------------------------------------------------------
// 5. A bridge across the periodic y boundary (L = 2.5 d, one cell across y): a touching pair
// whose contact point is at the boundary, drifting along y so that both particles wrap (several
// times, through neighbour rebuilds), behaves exactly as the same pair in open space.

constexpr double kPeriodicLength = 2.5 * kDiameter;

struct PeriodicPair {
  dem::ParticleSystem periodic, open;
};

// Particle 0 just above y = 0, particle 1 just below y = L; through the boundary particle 0's
// image at y + L is 2R - overlap above particle 1. The open twin holds the pair at those places.
PeriodicPair periodic_pair(double viscosity, const dem::Vec3& v0, const dem::Vec3& v1) {
  const double y0 = 0.3 * kDiameter;
  const double y1 = y0 + kPeriodicLength - 2 * kRadius + kInitialOverlap;
  dem::SystemConfig periodic = wet_config(
      time_step(), {{-0.01, 0, -0.01}, {0.01, kPeriodicLength, 0.01}}, kSurfaceTension, viscosity);
  periodic.periodic_y = true;
  dem::SystemConfig open = wet_config(time_step(), {{-0.01, -0.05, -0.01}, {0.01, 0.05, 0.01}},
                                      kSurfaceTension, viscosity);
  PeriodicPair p{dem::ParticleSystem(periodic), dem::ParticleSystem(open)};
  p.periodic.add_particle({0, y0, 0}, v0, kRadius, kDensity);
  p.periodic.add_particle({0, y1, 0}, v1, kRadius, kDensity);
  p.open.add_particle({0, y0 + kPeriodicLength, 0}, v0, kRadius, kDensity);
  p.open.add_particle({0, y1, 0}, v1, kRadius, kDensity);
  return p;
}

// Gap through the nearest image, m.
double periodic_gap(const dem::ParticleSystem& s) {
  double dy = s.particle(0).position_m.y - s.particle(1).position_m.y;
  if (s.config().periodic_y) dy -= kPeriodicLength * std::round(dy / kPeriodicLength);
  return std::abs(dy) - 2 * kRadius;
}

// The positions of the two systems differ only by the rounding of y +- L at each wrap
// (ulp(5 mm) ~ 1e-18 m), i.e. ~1e-14 of the force through exp(A h/R): 1e-9 is a wide margin.
TEST(WetPeriodic, BridgeThroughBoundaryMatchesOpenSpace) {
  const double h_r = rupture_distance();
  const double drift = -0.02, separation = 1e-3;  // m/s
  PeriodicPair p = periodic_pair(kViscosity, {}, {});
  p.periodic.advance(0);
  p.open.advance(0);
  ASSERT_EQ(p.periodic.bridge_count(), 1) << "no bridge across the periodic boundary";
  ASSERT_EQ(p.open.bridge_count(), 1);
  const Mikami k = sphere_sphere();
  double min_y = 1e300, max_y = -1e300;
  std::int64_t compared = 0;
  bool ruptured = false;
  for (std::int64_t step = 0; step < 1000000; ++step) {
    for (dem::ParticleSystem* s : {&p.periodic, &p.open}) {
      impose_velocity(*s, 0, {0, drift + 0.5 * separation, 0});
      impose_velocity(*s, 1, {0, drift - 0.5 * separation, 0});
      s->advance(1);
    }
    const dem::ParticleState a = p.periodic.particle(0), b = p.open.particle(0);
    min_y = std::min(min_y, a.position_m.y);
    max_y = std::max(max_y, a.position_m.y);
    ASSERT_EQ(p.periodic.bridge_count(), p.open.bridge_count()) << "step " << step;
    const double gap = periodic_gap(p.periodic);
    // The two systems' positions differ by rounding only: y +- L at each wrap and each drift's
    // rounding at a different magnitude of y (ulp ~1e-18 m, ~2e5 steps). 1e-13 m bounds it, and
    // moves the force by at most |A|/R * 1e-13 m ~ 6e-10 relative, inside the 1e-9 below.
    ASSERT_NEAR(gap, periodic_gap(p.open), 1e-13);
    if (gap <= 0) continue;
    if (gap <= h_r) {
      ASSERT_EQ(p.periodic.bridge_count(), 1) << "gap " << gap;
      // Particle 0 (image above particle 1) is pulled down (-y) by the bridge and the film.
      const double expected = -bridge_force(k, kSurfaceTension, gap, kRadius) +
                              squeeze_force(kViscosity, 0.5 * kRadius, separation, gap);
      ASSERT_NEAR(a.force_n.y / expected, 1, 1e-9) << "gap " << gap;
      ASSERT_NEAR(a.force_n.y / b.force_n.y, 1, 1e-9) << "gap " << gap;
      ASSERT_EQ(a.force_n.x, 0);
      ASSERT_EQ(a.force_n.z, 0);
      ++compared;
    } else {
      ruptured = true;
      ASSERT_EQ(p.periodic.bridge_count(), 0);
      ASSERT_TRUE(is_zero(a.force_n));
      break;
    }
  }
  std::printf(
      "[ periodic ] %lld samples, particle 0 visited y in [%.4g, %.4g] mm (L = %.4g mm), "
      "%lld rebuilds\n",
      static_cast<long long>(compared), 1e3 * min_y, 1e3 * max_y, 1e3 * kPeriodicLength,
      static_cast<long long>(p.periodic.neighbor_rebuilds()));
  EXPECT_TRUE(ruptured);
  EXPECT_GT(compared, 1000);
  // Both particles wrapped: particle 0 drifted ~6.8 mm = 1.4 L in -y.
  EXPECT_LT(min_y, 0.05 * kPeriodicLength);
  EXPECT_GT(max_y, 0.95 * kPeriodicLength);
}

// Free motion: a touching pair across the boundary, released with a relative separating speed v.
// The bridge's work to rupture is W = int_0^h_r F_lb dh (analytic, wet_support.hpp). With
// (1/2) m* v^2 = W/2 the pair stays bound, reaching the gap h_max where W(h_max) = W/2; with
// (1/2) m* v^2 = 2 W it escapes with (1/2) m* v_f^2 = W. Inviscid, e = 1.
struct FreeRun {
  double max_gap = -1;
  bool ruptured = false;
  double final_relative_speed = 0;
  std::int64_t steps = 0;
};

FreeRun free_run(dem::ParticleSystem& s, double max_time_s, double stop_gap) {
  FreeRun r;
  const auto max_steps = static_cast<std::int64_t>(max_time_s / s.config().time_step_s);
  for (; r.steps < max_steps; ++r.steps) {
    s.advance(1);
    const double gap = periodic_gap(s);
    r.max_gap = std::max(r.max_gap, gap);
    if (gap > rupture_distance()) {
      r.ruptured = true;
      EXPECT_EQ(s.bridge_count(), 0);
      r.final_relative_speed = s.particle(0).velocity_m_s.y - s.particle(1).velocity_m_s.y;
      if (gap > stop_gap) break;
    } else {
      EXPECT_EQ(s.bridge_count(), 1) << "gap " << gap;
    }
  }
  return r;
}

TEST(WetPeriodic, BridgeHoldsABoundPairAndReleasesAFastOne) {
  const double h_r = rupture_distance();
  const Mikami k = sphere_sphere();
  const double work = bridge_work(k, kSurfaceTension, h_r, kRadius);
  const double reduced_mass = 0.5 * sphere_mass(kRadius);
  const double drift = -0.05;  // m/s along y: the pair crosses the boundary

  // Bound: the turning gap solves W(h) = W/2 (bisection on the analytic work).
  {
    const double v = std::sqrt(work / reduced_mass);  // (1/2) m* v^2 = W/2
    PeriodicPair p = periodic_pair(0, {0, drift + 0.5 * v, 0}, {0, drift - 0.5 * v, 0});
    const FreeRun periodic = free_run(p.periodic, 0.03, 1e300);
    const FreeRun open = free_run(p.open, 0.03, 1e300);
    double lo = 0, hi = h_r;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (bridge_work(k, kSurfaceTension, mid, kRadius) < 0.5 * work ? lo : hi) = mid;
    }
    std::printf("[ periodic ] bound pair: largest gap %.6g m (energy: %.6g m, open space %.6g m)\n",
                periodic.max_gap, lo, open.max_gap);
    EXPECT_FALSE(periodic.ruptured);
    EXPECT_EQ(p.periodic.bridge_count(), 1);
    // Energy drift of velocity Verlet (bridge and e = 1 Hertz bounces, ~100 steps each) is
    // ~1e-4 of the energy and moves the turning gap by about as much (measured 7e-5): 5e-4.
    EXPECT_NEAR(periodic.max_gap / lo, 1, 5e-4);
    EXPECT_NEAR(periodic.max_gap / open.max_gap, 1, 1e-9);
  }
  // Escaping.
  {
    const double v = std::sqrt(4 * work / reduced_mass);  // (1/2) m* v^2 = 2 W
    PeriodicPair p = periodic_pair(0, {0, drift + 0.5 * v, 0}, {0, drift - 0.5 * v, 0});
    const FreeRun periodic = free_run(p.periodic, 0.03, 1.2 * h_r);
    const FreeRun open = free_run(p.open, 0.03, 1.2 * h_r);
    const double expected = std::sqrt(2 * work / reduced_mass);
    // The force stops within one step's gap dh = v dt past h_r: the work then misses up to
    // F_lb(h_r) dh, relative to the final energy W. The speed error is half the energy's.
    const double tolerance =
        0.5 * bridge_force(k, kSurfaceTension, h_r, kRadius) * v * time_step() / work + 1e-5;
    std::printf(
        "[ periodic ] escaping pair: final relative speed %.6g m/s (energy: %.6g m/s, "
        "open space %.6g m/s, tolerance %.1e)\n",
        periodic.final_relative_speed, expected, open.final_relative_speed, tolerance);
    EXPECT_TRUE(periodic.ruptured);
    EXPECT_EQ(p.periodic.bridge_count(), 0);
    EXPECT_NEAR(periodic.final_relative_speed / expected, 1, tolerance);
    EXPECT_NEAR(periodic.final_relative_speed / open.final_relative_speed, 1, 1e-9);
    EXPECT_EQ(periodic.steps, open.steps);
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// What a frame shows (ParticleSystem::contact_snapshot, written by dem/vtk.hpp): the contact count
// of each particle and each live bridge with its capillary force, which must be the law's force
// at the bridge's gap (the squeeze film left out), with its other end where the geometry puts it.

// An unequal pair pulled apart to a gap inside the rupture distance: no contact, one bridge, at
// Mikami's force for R = 2R*.
TEST(FrameSnapshot, AStretchedPairBridgeShowsTheLawsForceAtItsGap) {
  const double r1 = kRadius, r2 = 0.6 * kRadius;
  dem::ParticleSystem s(wet_config(time_step(), open_box()));
  s.add_particle({-(r1 - 0.5 * kInitialOverlap), 0, 0}, {}, r1, kDensity);
  s.add_particle({+(r2 - 0.5 * kInitialOverlap), 0, 0}, {}, r2, kDensity);
  s.advance(0);
  dem::ContactSnapshot touching = s.contact_snapshot();
  EXPECT_EQ(touching.contacts, (std::vector<std::int32_t>{1, 1}));
  ASSERT_EQ(touching.bridges.size(), 1u);
  const double speed = 0.01;
  double gap = 0;
  while (gap < 0.5 * rupture_distance()) {
    impose_velocity(s, 0, {-0.5 * speed, 0, 0});
    impose_velocity(s, 1, {+0.5 * speed, 0, 0});
    s.advance(1);
    gap = (s.particle(1).position_m.x - s.particle(0).position_m.x) - (r1 + r2);
  }
  const dem::ContactSnapshot stretched = s.contact_snapshot();
  EXPECT_EQ(stretched.contacts, (std::vector<std::int32_t>{0, 0}));
  ASSERT_EQ(stretched.bridges.size(), 1u);
  const dem::ContactSnapshot::Bridge& b = stretched.bridges[0];
  EXPECT_EQ(b.particle, 0);
  EXPECT_EQ(b.other_particle, 1);
  EXPECT_EQ(b.other_end_m.x, s.particle(1).position_m.x);
  const double r_star = r1 * r2 / (r1 + r2);
  EXPECT_NEAR(b.capillary_force_n / bridge_force(sphere_sphere(), kSurfaceTension, gap, 2 * r_star),
              1, 1e-12);
}

// A sphere in a corner touching the floor and a side wall: two contacts, two wall bridges, each
// ending at the wall's point closest to the centre, each at the sphere-wall law's contact force.
TEST(FrameSnapshot, ACornerSphereShowsTwoWallContactsAndTheirBridges) {
  dem::SystemConfig config = wet_config(time_step(), open_box());
  config.segment_walls = {floor_wall(), {0, 0.1, 0, 0}};
  dem::ParticleSystem s(config);
  const double centre = kRadius - kInitialOverlap;
  s.add_particle({centre, 0, centre}, {}, kRadius, kDensity);
  s.advance(0);
  const dem::ContactSnapshot snapshot = s.contact_snapshot();
  EXPECT_EQ(snapshot.contacts, (std::vector<std::int32_t>{2}));
  ASSERT_EQ(snapshot.bridges.size(), 2u);
  const double contact_force = bridge_force(sphere_wall(), kSurfaceTension, 0, kRadius);
  for (const dem::ContactSnapshot::Bridge& b : snapshot.bridges) {
    EXPECT_EQ(b.other_particle, -1);
    EXPECT_NEAR(b.capillary_force_n / contact_force, 1, 1e-12);
  }
  EXPECT_NEAR(snapshot.bridges[0].other_end_m.z, 0, 1e-15);  // on the floor, below the centre
  EXPECT_NEAR(snapshot.bridges[0].other_end_m.x, centre, 1e-15);
  EXPECT_NEAR(snapshot.bridges[1].other_end_m.x, 0, 1e-15);  // on the side wall, beside it
  EXPECT_NEAR(snapshot.bridges[1].other_end_m.z, centre, 1e-15);
}

// A dry system shows its contacts and no bridges.
TEST(FrameSnapshot, ADrySystemShowsContactsAndNoBridges) {
  dem::SystemConfig config = wet_config(time_step(), open_box());
  config.liquid = {};
  dem::ParticleSystem s(config);
  s.add_particle({-(kRadius - 0.5 * kInitialOverlap), 0, 0}, {}, kRadius, kDensity);
  s.add_particle({+(kRadius - 0.5 * kInitialOverlap), 0, 0}, {}, kRadius, kDensity);
  s.add_particle({0, 0, 0.01}, {}, kRadius, kDensity);
  s.advance(0);
  const dem::ContactSnapshot snapshot = s.contact_snapshot();
  EXPECT_EQ(snapshot.contacts, (std::vector<std::int32_t>{1, 1, 0}));
  EXPECT_TRUE(snapshot.bridges.empty());
}
