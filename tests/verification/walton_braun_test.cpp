// Walton and Braun's hysteretic contact (dem/include/dem/laws/walton_braun.hpp) against its closed
// forms. The law: loading on k1, unloading and reloading on k2 = k1/e^2 through
// delta_0 = delta_max (1 - k1/k2), no tension. A head-on impact at approach speed v then loads
// to delta_max = v sqrt(m*/k1) (all the kinetic energy in the k1 spring), rebounds at e v exactly
// (the k2 branch returns k1/k2 of that energy), and lasts (pi/2) sqrt(m*/k1) (1 + e): a quarter
// period on each branch.
#include "dem/laws/walton_braun.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "verification_support.hpp"

namespace {

using namespace verification;

TEST(WaltonBraunLaw, LoadsOnK1UnloadsOnK2AndReloadsBackOntoTheLoadingLine) {
  const double k1 = 1e4, e = 0.5;  // k2 = 4e4 N/m
  const dem::WaltonBraun::Params p = dem::WaltonBraun::Params::from_material(k1, e);
  EXPECT_EQ(p.unloading_stiffness_n_m, 4e4);
  EXPECT_DOUBLE_EQ(p.tangential_stiffness_n_m, 2.0 / 7.0 * k1);
  double max_overlap_m = 0;
  const auto force_at = [&](double overlap_m) {
    const dem::ContactStiffness k = dem::WaltonBraun::evaluate(p, overlap_m, 0, 0, max_overlap_m);
    EXPECT_EQ(k.normal_damping_n_s_m, 0.0);
    EXPECT_EQ(k.tangential_damping_n_s_m, 0.0);
    return k.normal_elastic_force_n;
  };
  // Forces of order 0.1 N from differences of order 1 N: 1e-15 N is a few roundings.
  constexpr double kRounding = 1e-15;
  EXPECT_NEAR(force_at(1e-5), 0.1, kRounding);  // loading: k1 delta
  EXPECT_NEAR(force_at(2e-5), 0.2, kRounding);
  EXPECT_EQ(max_overlap_m, 2e-5);
  // delta_0 = 2e-5 (1 - 1/4) = 1.5e-5.
  EXPECT_NEAR(force_at(1.8e-5), 4e4 * 0.3e-5, kRounding);  // unloading on k2
  EXPECT_NEAR(force_at(1.5e-5), 0.0, kRounding);
  EXPECT_EQ(force_at(1.0e-5), 0.0);  // below delta_0: no tension
  EXPECT_EQ(max_overlap_m, 2e-5);
  EXPECT_NEAR(force_at(1.9e-5), 4e4 * 0.4e-5, kRounding);  // reloading on the same k2 line
  EXPECT_NEAR(force_at(2.5e-5), 0.25, kRounding);          // past delta_max: the loading line again
  EXPECT_EQ(max_overlap_m, 2.5e-5);
}

struct Impact {
  double restitution = 0;
  double contact_time_s = 0;
  double max_overlap_m = 0;
  std::int64_t rebuilds_in_contact = 0;  // neighbour-list rebuilds while the pair touched
};

// Two equal spheres approaching head-on along x at relative speed v, without gravity; with
// `rebuilder`, a third sphere far from them flies fast enough to force a neighbour-list rebuild
// every few steps, with the particles renumbered in space at each.
Impact head_on(double approach_speed_m_s, double restitution, double dt, bool rebuilder = false) {
  dem::SystemConfig config =
      base_config(dem::ContactModel::walton_braun, dt, {{-0.05, -0.01, -0.01}, {0.05, 0.01, 0.01}});
  config.particle_particle = {restitution, 0.0, 0.0};
  config.reorder_in_space = rebuilder;
  dem::ParticleSystem system(config);
  const double gap_m = 1e-6;
  const double half_speed = 0.5 * approach_speed_m_s;
  system.add_particle({-kRadius - gap_m / 2, 0, 0}, {half_speed, 0, 0}, kRadius, kDensity);
  system.add_particle({kRadius + gap_m / 2, 0, 0}, {-half_speed, 0, 0}, kRadius, kDensity);
  if (rebuilder) {
    system.add_particle({-0.04, 0, 0.005}, {0, 0, 0}, kRadius, kDensity);
    system.add_particle({0.04, 0, -0.005}, {-100.0, 0, 0}, kRadius, kDensity);
  }
  Impact impact;
  std::int64_t contact_steps = 0;
  bool contact_seen = false;
  std::int64_t rebuilds_at_contact = 0;
  for (std::int64_t step = 0; step < 1000000; ++step) {
    system.advance(1);
    // Find the pair by id: renumbering moves them in the store.
    dem::ParticleState left{}, right{};
    for (std::size_t i = 0; i < system.size(); ++i) {
      const dem::ParticleState q = system.particle(i);
      if (q.id == 0) left = q;
      if (q.id == 1) right = q;
    }
    const bool touching = left.force_n.x != 0;
    const double overlap_m = 2 * kRadius - (right.position_m.x - left.position_m.x);
    if (touching) {
      if (!contact_seen) rebuilds_at_contact = system.neighbor_rebuilds();
      contact_seen = true;
      ++contact_steps;
      impact.max_overlap_m = std::max(impact.max_overlap_m, overlap_m);
    } else if (contact_seen) {
      impact.restitution = (right.velocity_m_s.x - left.velocity_m_s.x) / approach_speed_m_s;
      impact.rebuilds_in_contact = system.neighbor_rebuilds() - rebuilds_at_contact;
      break;
    }
  }
  impact.contact_time_s = static_cast<double>(contact_steps) * dt;
  return impact;
}

// The restitution is a property of the law, not of the speed (unlike a Hertz dashpot's without
// its calibration): the same e over two decades of approach speed. Velocity Verlet integrates the
// piecewise-linear force to second order; at t_c/2000 the measured e, duration and peak overlap
// agree with the closed forms to better than 0.1% (a step is 0.05% of the contact).
TEST(WaltonBraunImpact, RestitutionIsTheSquareRootOfK1OverK2AtEverySpeed) {
  const double effective_mass_kg = 0.5 * sphere_mass(kRadius);
  for (const double e : {0.3, 0.6, 0.9}) {
    const double t_c = walton_braun_contact_time(kLinearStiffness, effective_mass_kg, e);
    for (const double v : {0.02, 0.2, 2.0}) {
      const Impact impact = head_on(v, e, t_c / 2000);
      EXPECT_NEAR(impact.restitution / e, 1.0, 1e-3) << "e = " << e << ", v = " << v;
      EXPECT_NEAR(impact.contact_time_s / t_c, 1.0, 1e-3) << "e = " << e << ", v = " << v;
      const double max_overlap_m = v * std::sqrt(effective_mass_kg / kLinearStiffness);
      EXPECT_NEAR(impact.max_overlap_m / max_overlap_m, 1.0, 1e-3) << "e = " << e << ", v = " << v;
    }
  }
}

// The largest overlap is the contact's history: rebuilt lists and renumbered particles mid-contact
// must carry it, or the unloading would restart on the loading line and the rebound be elastic.
TEST(WaltonBraunImpact, TheLargestOverlapSurvivesNeighbourRebuildsAndRenumbering) {
  const double e = 0.5, v = 0.2;
  const double t_c = walton_braun_contact_time(kLinearStiffness, 0.5 * sphere_mass(kRadius), e);
  const Impact quiet = head_on(v, e, t_c / 2000);
  const Impact rebuilt = head_on(v, e, t_c / 2000, true);
  EXPECT_GT(rebuilt.rebuilds_in_contact, 20) << "the test must rebuild the list during the contact";
  EXPECT_EQ(rebuilt.restitution, quiet.restitution);
  EXPECT_EQ(rebuilt.max_overlap_m, quiet.max_overlap_m);
  EXPECT_EQ(rebuilt.contact_time_s, quiet.contact_time_s);
}

}  // namespace
