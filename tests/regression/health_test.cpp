// Numerical health: a failing run stops as diverged with a message naming the step, the particle
// and the quantity, never silently (docs/physics.md, Contact; the solver issue's "Numerical
// health").
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dem/simulation.hpp"
#include "dem/system.hpp"
#include "regression_support.hpp"

namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

dem::SystemConfig open_box() {
  dem::SystemConfig c;
  c.youngs_modulus_pa = 5e7;
  c.poisson_ratio = 0.3;
  c.particle_particle = {0.9, 0.2, 0};
  c.particle_wall = {0.9, 0.2, 0};
  c.gravity_m_s2 = 9.81;
  c.time_step_s = 5e-6;
  c.neighbor_skin_m = 2e-4;
  c.domain = {{-0.01, -0.01, 0}, {0.01, 0.01, 0.02}};
  c.segment_walls = {{-0.01, 0, 0.01, 0}};
  return c;
}

TEST(Health, NonFiniteVelocityNamesTheParticle) {
  dem::ParticleSystem system(open_box());
  system.add_particle({0, 0, 0.005}, {}, 1e-3, 2500);
  const auto bad = system.add_particle(
      {0.005, 0, 0.005}, {std::numeric_limits<double>::quiet_NaN(), 0, 0}, 1e-3, 2500);
  system.advance(1);
  const auto issue = system.check_health();
  ASSERT_TRUE(issue.has_value());
  EXPECT_EQ(issue->particle_id, bad);
  EXPECT_EQ(issue->step, 1);
  EXPECT_THAT(issue->quantity, HasSubstr("not finite"));
}

// A blow-up flings a particle anywhere, or to NaN, between two health checks; the rebuilds in
// between must neither wrap it by more periods than an int8 holds nor cast its position to a cell
// index out of int32's range (undefined behaviour the checkpoint fuzzer found; the sanitized
// suite, with float-cast-overflow, runs this). The run goes on to the health check, which reports
// the particle.
TEST(Health, AParticleFlungFarOrToNaNIsReportedWithoutUndefinedBehaviour) {
  dem::SystemConfig c = open_box();
  c.periodic_y = true;
  for (const double speed : {1e12, std::numeric_limits<double>::quiet_NaN()}) {
    dem::ParticleSystem system(c);
    system.add_particle({0, 0, 0.005}, {}, 1e-3, 2500);
    const auto flung = system.add_particle({0.005, 0, 0.005}, {speed, speed, speed}, 1e-3, 2500);
    system.advance(3);  // a rebuild at every step: the particle moves far past half the skin
    const auto issue = system.check_health();
    ASSERT_TRUE(issue.has_value()) << speed;
    EXPECT_EQ(issue->particle_id, flung);
  }
}

TEST(Health, ParticleLeavingTheDomainIsReported) {
  dem::ParticleSystem system(open_box());
  const auto rocket = system.add_particle({0, 0, 0.005}, {0, 0, 20}, 1e-3, 2500);
  system.advance(10);
  EXPECT_FALSE(system.check_health().has_value());  // still inside after 1 mm
  system.advance(400);                              // 40 mm up: past the top of the box
  const auto issue = system.check_health();
  ASSERT_TRUE(issue.has_value());
  EXPECT_EQ(issue->particle_id, rocket);
  EXPECT_THAT(issue->quantity, HasSubstr("outside the domain"));
}

TEST(Health, ExcessiveOverlapIsReportedOnceAboveTheThreshold) {
  dem::SystemConfig c = open_box();
  c.gravity_m_s2 = 0;
  c.max_overlap_fraction = 0.05;
  // At 5 m/s and this time step the spheres overlap far more than 5% of d before they part.
  c.time_step_s = 2e-5;
  dem::ParticleSystem system(c);
  system.add_particle({-0.0015, 0, 0.01}, {5, 0, 0}, 1e-3, 2500);
  system.add_particle({0.0015, 0, 0.01}, {-5, 0, 0}, 1e-3, 2500);
  system.advance(20);
  const auto issue = system.check_health();
  ASSERT_TRUE(issue.has_value());
  EXPECT_THAT(issue->quantity, HasSubstr("exceeds numerics.max_overlap_fraction = 0.05"));
}

TEST(Health, GentleContactIsHealthy) {
  dem::ParticleSystem system(open_box());
  system.add_particle({0, 0, 0.0011}, {}, 1e-3, 2500);
  system.advance(20000);  // 0.1 s resting on the floor
  EXPECT_FALSE(system.check_health().has_value());
  EXPECT_LT(system.max_overlap_fraction_seen(), 0.01);
}

TEST(Health, SimulationStopsAsDivergedNamingStepParticleAndQuantity) {
  dem::Scene scene = regression::shipped_scene("small-flat.yaml");
  scene.particles.count = 200;
  // The settling bed's ordinary overlaps (about 0.1% of d) exceed this threshold.
  scene.numerics.max_overlap_fraction = 1e-4;
  const dem::RunResult result = dem::Simulation(scene).run();
  EXPECT_EQ(result.status, dem::RunStatus::diverged);
  EXPECT_EQ(result.end_reason, dem::EndReason::diverged);
  EXPECT_THAT(result.message, MatchesRegex("step [0-9]+, particle [0-9]+: overlap .* exceeds "
                                           "numerics.max_overlap_fraction = 0.0001"));
}

}  // namespace
