// Energy conservation in an elastic, frictionless granular gas.
//
// Thirty spheres in a closed box (four segment walls in the xz-plane and two PlaneWallY faces),
// no gravity, e = 1 and mu = 0 everywhere, random initial velocities from a fixed seed. With
// these settings the contact forces are conservative (no dashpot, no tangential force), so the
// only energy besides the kinetic one is the elastic energy stored in the overlaps. The
// engine has no elastic-energy accessor, so the kinetic energy is compared only at steps where
// no particle touches anything (all contact forces, evaluated at the current positions, are
// zero): there the kinetic energy is the whole energy.
//
// Tolerance: velocity Verlet is symplectic for position-dependent forces, but a contact opens
// and closes between steps, where the force law is not smooth (F ~ delta^(3/2) for Hertz, a kink
// at delta = 0 for the linear spring). Each collision then changes the energy by a small,
// phase-dependent amount of order (dt/t_c)^2 (the impact test sees 1e-6 on the speed at
// t_c/200); with dt ~ t_c/200 (Hertz) or t_c/100 (linear) and ~900 collisions these errors add
// up to 1e-5..1e-4 (measured: 5e-6 Hertz, 5e-5 linear). The test asks 2e-4, five times tighter
// than the brief's 1e-3, still with room for the random walk. It also checks that every particle
// collided several times (otherwise conserving energy would be trivial) and that the gas was
// contact-free at many sampling instants.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "random.hpp"
#include "verification_support.hpp"

namespace {

using namespace verification;

constexpr double kBoxX = 20e-3, kBoxY = 10e-3, kBoxZ = 20e-3;  // m

struct GasRun {
  std::size_t particles = 0;
  double initial_energy_j = 0;
  double max_relative_error = 0;  // over the contact-free samples
  double final_relative_error = 0;
  std::int64_t contact_free_samples = 0;
  std::int64_t min_collisions = 0;  // per particle
  std::int64_t total_collisions = 0;
  double max_overlap_fraction = 0;
};

GasRun run_gas(dem::ContactModel model, double dt, double duration_s) {
  dem::SystemConfig config =
      base_config(model, dt, {{-2e-3, -2e-3, -2e-3}, {kBoxX + 2e-3, kBoxY + 2e-3, kBoxZ + 2e-3}});
  config.segment_walls = {
      {0, 0, kBoxX, 0}, {kBoxX, 0, kBoxX, kBoxZ}, {kBoxX, kBoxZ, 0, kBoxZ}, {0, kBoxZ, 0, 0}};
  config.plane_walls = {{0, 1}, {kBoxY, -1}};
  dem::ParticleSystem system(config);

  // A 5 x 2 x 3 lattice with jitter: no initial contact, none with a wall.
  dem::SplitMix64 random(20240611);
  const int nx = 5, ny = 2, nz = 3;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      for (int k = 0; k < nz; ++k) {
        const dem::Vec3 position{(i + 0.5) * kBoxX / nx + 0.5e-3 * random.symmetric(),
                                 (j + 0.5) * kBoxY / ny + 0.5e-3 * random.symmetric(),
                                 (k + 0.5) * kBoxZ / nz + 0.5e-3 * random.symmetric()};
        const dem::Vec3 velocity{random.symmetric(), random.symmetric(), random.symmetric()};
        system.add_particle(position, velocity, kRadius, kDensity);
      }
    }
  }
  const std::size_t n = system.size();

  GasRun r;
  r.particles = n;
  r.initial_energy_j = system.kinetic_energy_j();
  std::vector<std::int64_t> collisions(n, 0);
  std::vector<char> touching(n, 0);
  const auto steps = static_cast<std::int64_t>(duration_s / dt);
  bool contact_free = true;
  for (std::int64_t step = 0; step < steps || !contact_free; ++step) {
    system.advance(1);
    contact_free = true;
    for (std::size_t i = 0; i < n; ++i) {
      const bool now = !is_zero(system.particle(i).force_n);
      if (now && !touching[i]) ++collisions[i];
      touching[i] = now;
      contact_free = contact_free && !now;
    }
    if (contact_free) {
      const double error = system.kinetic_energy_j() / r.initial_energy_j - 1;
      r.max_relative_error = std::max(r.max_relative_error, std::abs(error));
      r.final_relative_error = error;
      ++r.contact_free_samples;
    }
  }
  r.min_collisions = *std::min_element(collisions.begin(), collisions.end());
  for (std::int64_t c : collisions) r.total_collisions += c;
  r.max_overlap_fraction = system.max_overlap_fraction_seen();
  // Frictionless: no particle ever spins.
  for (std::size_t i = 0; i < n; ++i) EXPECT_TRUE(is_zero(system.particle(i).spin_rad_s));
  return r;
}

class ElasticGas : public ::testing::TestWithParam<dem::ContactModel> {};

TEST_P(ElasticGas, KineticEnergyIsConservedBetweenCollisions) {
  const dem::ContactModel model = GetParam();
  // dt = 0.02 t_R (Hertz: about t_c/200 at 1 m/s) or t_c/100 of a particle pair (linear).
  const double dt =
      model == dem::ContactModel::hertz_mindlin
          ? 0.02 * rayleigh_time()
          : linear_contact_time(kLinearStiffness, 0.5 * sphere_mass(kRadius), 1.0) / 100;
  const GasRun r = run_gas(model, dt, 0.1);

  EXPECT_GE(r.min_collisions, 5) << "too dilute: some particle hardly collided";
  EXPECT_GT(r.contact_free_samples, 1000);
  EXPECT_LT(r.max_relative_error, 2e-4);
  EXPECT_LT(std::abs(r.final_relative_error), 2e-4);
  EXPECT_LT(r.max_overlap_fraction, 0.05);

  std::printf(
      "  %zu-particle gas: %lld collisions (min %lld per particle), %lld contact-free "
      "samples, max |dKE/KE| %.2e, final %.2e, max overlap %.3g d\n",
      r.particles, static_cast<long long>(r.total_collisions),
      static_cast<long long>(r.min_collisions), static_cast<long long>(r.contact_free_samples),
      r.max_relative_error, r.final_relative_error, r.max_overlap_fraction);
}

INSTANTIATE_TEST_SUITE_P(BothModels, ElasticGas,
                         ::testing::Values(dem::ContactModel::hertz_mindlin,
                                           dem::ContactModel::linear_spring_dashpot),
                         contact_model_test_name);

// The same gas with dissipation (e = 0.8) must lose energy: the sampling above would detect a
// non-conservative scheme.
TEST(DissipativeGas, LosesEnergy) {
  dem::SystemConfig config = base_config(dem::ContactModel::hertz_mindlin, 0.02 * rayleigh_time(),
                                         {{-2e-3, -2e-3, -2e-3}, {12e-3, 12e-3, 12e-3}});
  config.particle_particle.restitution = 0.8;
  config.particle_wall.restitution = 0.8;
  config.segment_walls = {
      {0, 0, 10e-3, 0}, {10e-3, 0, 10e-3, 10e-3}, {10e-3, 10e-3, 0, 10e-3}, {0, 10e-3, 0, 0}};
  config.plane_walls = {{0, 1}, {10e-3, -1}};
  dem::ParticleSystem system(config);
  dem::SplitMix64 random(7);
  for (int i = 0; i < 8; ++i) {
    const dem::Vec3 position{2.5e-3 + 5e-3 * (i & 1), 2.5e-3 + 5e-3 * ((i >> 1) & 1),
                             2.5e-3 + 5e-3 * ((i >> 2) & 1)};
    system.add_particle(position, {random.symmetric(), random.symmetric(), random.symmetric()},
                        kRadius, kDensity);
  }
  const double initial = system.kinetic_energy_j();
  system.advance(static_cast<std::int64_t>(0.02 / (0.02 * rayleigh_time())));
  EXPECT_LT(system.kinetic_energy_j(), 0.9 * initial);
}

}  // namespace
