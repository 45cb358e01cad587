// A sphere dropped onto a floor: the restitution of the normal dashpot, for the dashpot contact
// models, and of the hysteresis, for Walton-Braun's (which has e = sqrt(k1/k2) by construction
// and no dashpot; its closed forms are in walton_braun_test.cpp).
//
// A sphere falls from rest through h0 onto the floor z = 0 (contact when its centre is below
// z = R). Free flight under constant gravity is integrated exactly by velocity Verlet, so the
// speed of the discrete trajectory where it crosses z = R is sqrt(v_z^2 + 2 g (z - R)) from any
// contact-free step; the rebound apex is then h1 = v_out^2 / (2 g) above z = R, and
// h1/h0 = (v_out/v_in)^2 = e^2.
//
// Both models are calibrated so that an isolated head-on impact has restitution exactly e:
// the linear dashpot analytically (a damped oscillator returning to zero overlap), the
// Hertz-Mindlin dashpot c_n = 2 sqrt(5/6) zeta sqrt(S_n m*) numerically (an RK4 integration of
// m d'' = -K d^1.5 - c(d) d' reproduces e to 1e-7 for e in [0.05, 0.99]). What separates the
// measurement from e here:
//   - gravity acting during the contact: from an RK4 integration of the same equations with g,
//     -0.16% (linear) and -0.20% (Hertz) on e at e = 0.3, -0.05% at e = 0.6, < 0.01% at 0.9;
//   - time discretisation, first order in dt for this dissipative contact: the dashpot sees
//     the half-step velocity v(n+1/2) (as in LAMMPS), and the linear dashpot force jumps to
//     -c_n v where the contact opens and closes between two steps. Over impact phases the worst
//     error on e at e = 0.3 and dt = t_c/200 is -1.0% (linear) and -0.4% (Hertz), halving with
//     dt (BounceConvergence below). The apex test therefore uses dt = t_c/1000, where it is
//     below 0.2% (linear) and 0.1% (Hertz).
// Hence 1% on h1/h0 (the brief) and 0.5% on e itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "verification_support.hpp"

namespace {

using namespace verification;

constexpr double kDropHeight = 20e-3;  // m of free fall before the first contact

struct BounceCase {
  dem::ContactModel model;
  double restitution;
};

struct Bounce {
  double impact_speed_m_s = 0;   // at z = R, falling
  double rebound_speed_m_s = 0;  // at z = R, rising
  double apex_height_m = 0;      // first rebound apex of the centre above z = R
  double contact_time_s = 0;     // steps with a contact force, times dt
  double max_overlap_m = 0;
  bool left_floor = false;
};

// Duration of the impact at the drop's impact speed: exact for the linear models, the elastic
// Hertz value for Hertz-Mindlin (the damped contact lasts up to 20% longer).
double reference_contact_time(dem::ContactModel model, double restitution) {
  const double m = sphere_mass(kRadius);
  if (model == dem::ContactModel::linear_spring_dashpot) {
    return linear_contact_time(kLinearStiffness, m, restitution);
  }
  if (model == dem::ContactModel::walton_braun) {
    return walton_braun_contact_time(kLinearStiffness, m, restitution);
  }
  return hertz_impact(m, kRadius, effective_youngs_modulus(), std::sqrt(2 * kGravity * kDropHeight))
      .contact_time_s;
}

// Speed where the free-flight parabola through the state crosses z = R.
double speed_at_contact_height(const dem::ParticleState& p, double gravity) {
  const double v = p.velocity_m_s.z;
  return std::sqrt(v * v + 2 * gravity * (p.position_m.z - kRadius));
}

// One sphere released at height z0 with vertical velocity vz0, followed through its first
// contact with the floor and up to its rebound apex (or, without gravity, until it has left).
Bounce bounce(const BounceCase& c, double dt, double gravity, double z0, double vz0) {
  dem::SystemConfig config = base_config(c.model, dt, {{-0.01, -0.01, -0.005}, {0.01, 0.01, 0.03}});
  config.gravity_m_s2 = gravity;
  config.particle_wall = {c.restitution, 0.0, 0.0};
  config.segment_walls = {floor_wall()};
  dem::ParticleSystem system(config);
  system.add_particle({0, 0, z0}, {0, 0, vz0}, kRadius, kDensity);

  Bounce b;
  enum class Phase { falling, contact, rising } phase = Phase::falling;
  dem::ParticleState last_free = system.particle(0);
  std::int64_t contact_steps = 0;
  const std::int64_t max_steps = static_cast<std::int64_t>(0.2 / dt);
  for (std::int64_t step = 0; step < max_steps; ++step) {
    system.advance(1);
    const dem::ParticleState p = system.particle(0);
    const bool touching = p.force_n.z != 0;
    if (phase == Phase::falling) {
      if (touching) {
        b.impact_speed_m_s = speed_at_contact_height(last_free, gravity);
        phase = Phase::contact;
      } else {
        last_free = p;
      }
    }
    if (phase == Phase::contact) {
      if (touching) {
        ++contact_steps;
        b.max_overlap_m = std::max(b.max_overlap_m, kRadius - p.position_m.z);
      } else {
        b.rebound_speed_m_s = speed_at_contact_height(p, gravity);
        b.left_floor = true;
        phase = Phase::rising;
        if (gravity == 0) break;
      }
    }
    if (phase == Phase::rising) {
      EXPECT_FALSE(touching) << "touched the floor again before the apex";
      b.apex_height_m = std::max(b.apex_height_m, p.position_m.z - kRadius);
      if (p.velocity_m_s.z < 0) break;
    }
  }
  EXPECT_TRUE(b.left_floor) << "the sphere never left the floor";
  b.contact_time_s = static_cast<double>(contact_steps) * dt;
  return b;
}

Bounce drop(const BounceCase& c, double dt) {
  return bounce(c, dt, kGravity, kRadius + kDropHeight, 0);
}

class BounceTest : public ::testing::TestWithParam<BounceCase> {};

// The restitution the drop should show. A Walton-Braun contact lets go at delta_0 =
// delta_max (1 - e^2), still indented, and the sphere then rises through delta_0 against gravity
// before it reaches z = R: v_out^2 = (e v)^2 - 2 g delta_0 with delta_max = v sqrt(m/k1). At e =
// 0.3 that is -0.51% on e, above the dashpot models' -0.2% from gravity during the contact.
double expected_restitution(const BounceCase& c, double impact_speed_m_s) {
  if (c.model != dem::ContactModel::walton_braun) return c.restitution;
  const double max_overlap_m =
      impact_speed_m_s * std::sqrt(sphere_mass(kRadius) / kLinearStiffness);
  const double release_overlap_m = max_overlap_m * (1 - c.restitution * c.restitution);
  const double release_speed_m_s = c.restitution * impact_speed_m_s;
  return std::sqrt(release_speed_m_s * release_speed_m_s - 2 * kGravity * release_overlap_m) /
         impact_speed_m_s;
}

TEST_P(BounceTest, ReboundApexIsRestitutionSquaredTimesDropHeight) {
  const BounceCase c = GetParam();
  const double dt = reference_contact_time(c.model, c.restitution) / 1000;
  const Bounce b = drop(c, dt);

  // The fall is integrated exactly: the impact speed is sqrt(2 g h0) to rounding.
  EXPECT_NEAR(b.impact_speed_m_s / std::sqrt(2 * kGravity * kDropHeight), 1.0, 1e-9);

  const double expected_e = expected_restitution(c, b.impact_speed_m_s);
  const double restitution = b.rebound_speed_m_s / b.impact_speed_m_s;
  EXPECT_NEAR(restitution / expected_e, 1.0, 5e-3) << "measured e = " << restitution;
  if (c.model == dem::ContactModel::walton_braun) {
    // No dashpot jumps where the contact opens and closes: the closed form holds far closer.
    EXPECT_NEAR(restitution / expected_e, 1.0, 1e-4) << "measured e = " << restitution;
  }

  const double height_ratio = b.apex_height_m / kDropHeight;
  const double expected = expected_e * expected_e;
  EXPECT_NEAR(height_ratio / expected, 1.0, 1e-2)
      << "h1/h0 = " << height_ratio << ", e^2 = " << expected;

  // The overlaps stay small (the soft-contact premise).
  EXPECT_LT(b.max_overlap_m, 0.02 * kDiameter);

  std::printf(
      "  e = %.2f: measured e = %.6f (%+.3f%%), h1/h0 = %.6f vs e^2 = %.6f (%+.3f%%), "
      "t_c = %.4g s, max overlap %.3g d\n",
      c.restitution, restitution, 100 * (restitution / expected_e - 1), height_ratio, expected,
      100 * (height_ratio / expected - 1), b.contact_time_s, b.max_overlap_m / kDiameter);
}

std::string case_name(const ::testing::TestParamInfo<BounceCase>& info) {
  return contact_model_name(info.param.model) + "_e0" +
         std::to_string(static_cast<int>(std::lround(info.param.restitution * 10)));
}

INSTANTIATE_TEST_SUITE_P(
    EveryModel, BounceTest,
    ::testing::Values(BounceCase{dem::ContactModel::hertz_mindlin, 0.3},
                      BounceCase{dem::ContactModel::hertz_mindlin, 0.6},
                      BounceCase{dem::ContactModel::hertz_mindlin, 0.9},
                      BounceCase{dem::ContactModel::linear_spring_dashpot, 0.3},
                      BounceCase{dem::ContactModel::linear_spring_dashpot, 0.6},
                      BounceCase{dem::ContactModel::linear_spring_dashpot, 0.9},
                      BounceCase{dem::ContactModel::walton_braun, 0.3},
                      BounceCase{dem::ContactModel::walton_braun, 0.6},
                      BounceCase{dem::ContactModel::walton_braun, 0.9}),
    case_name);

// The linear contact lasts exactly the damped half period pi / (omega_0 sqrt(1 - zeta^2)):
// gravity shifts it by O(g/(omega v)) < 1e-3, counting steps adds at most one dt (1e-3 of t_c).
TEST(BounceLinear, ContactLastsTheDampedHalfPeriod) {
  for (double e : {0.3, 0.6, 0.9}) {
    const double expected = reference_contact_time(dem::ContactModel::linear_spring_dashpot, e);
    const Bounce b = drop({dem::ContactModel::linear_spring_dashpot, e}, expected / 1000);
    EXPECT_NEAR(b.contact_time_s / expected, 1.0, 3e-3) << "e = " << e;
  }
}

// Without gravity the only error left on the restitution is the time discretisation, and it
// depends on where the contact starts and ends between two steps: the linear dashpot force jumps
// to -c_n v at both ends of the contact, and the dashpot sees the half-step velocity. The error
// is first order in dt: its worst case over ten impact phases (initial gaps spread over one
// step's travel) halves when dt halves, and is about -1.0% (linear) and -0.4% (Hertz) at
// e = 0.3 and dt = t_c/200 (the discretisation budget of the apex test above, at t_c/1000, is
// hence 0.2% and 0.1%).
TEST(BounceConvergence, DashpotRestitutionErrorIsFirstOrderInTimeStep) {
  for (dem::ContactModel model :
       {dem::ContactModel::hertz_mindlin, dem::ContactModel::linear_spring_dashpot}) {
    const double e = 0.3;
    const double v = std::sqrt(2 * kGravity * kDropHeight);
    const double t_c = reference_contact_time(model, e);
    auto worst_error = [&](double steps_per_contact) {
      const double dt = t_c / steps_per_contact;
      double worst = 0;
      for (int phase = 0; phase < 10; ++phase) {
        const double gap = 1e-5 + 0.1 * phase * v * dt;
        const Bounce b = bounce({model, e}, dt, 0, kRadius + gap, -v);
        EXPECT_NEAR(b.impact_speed_m_s, v, 1e-12);
        const double error = b.rebound_speed_m_s / b.impact_speed_m_s / e - 1;
        worst = std::max(worst, std::abs(error));
      }
      return worst;
    };
    const double coarse = worst_error(100), fine = worst_error(200), finest = worst_error(400);
    std::printf("  %s e = 0.3: worst |error| on e at t_c/100, /200, /400: %.4f%% %.4f%% %.4f%%\n",
                model == dem::ContactModel::hertz_mindlin ? "Hertz" : "linear", 100 * coarse,
                100 * fine, 100 * finest);
    EXPECT_NEAR(coarse / fine, 2.0, 0.3);
    EXPECT_NEAR(fine / finest, 2.0, 0.3);
    EXPECT_LT(fine, 1.2e-2);
  }
}

}  // namespace
