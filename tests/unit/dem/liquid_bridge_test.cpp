// Unit tests of the wet-cohesion laws (docs/physics.md, Wet cohesion): the Mikami liquid-bridge
// force, the Lian rupture distance and the viscous squeeze film, each checked against the published
// formulas written out again here, independently of dem/laws/*.hpp.
#include "dem/laws/liquid_bridge.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "dem/laws/cohesion.hpp"
#include "dem/laws/squeeze_film.hpp"
#include "dem/system.hpp"

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kGamma = 0.072;  // water, N/m
constexpr double kRadius = 1e-3;  // m
constexpr double kDegree = kPi / 180;

// docs/physics.md, Wet cohesion coefficients, typed in from Mikami et al. (1998) (not from
// liquid_bridge.hpp).
struct Coefficients {
  double a, b, c;
};

Coefficients spec_sphere_sphere(double v, double beta) {
  const double l = std::log(v);
  return {-1.1 * std::pow(v, -0.53), (-0.34 * l - 0.96) * beta * beta - 0.019 * l + 0.48,
          0.0042 * l + 0.078};
}

Coefficients spec_sphere_wall(double v, double beta) {
  const double l = std::log(v);
  return {-1.9 * std::pow(v, -0.51), (-0.016 * l - 0.76) * beta * beta - 0.012 * l + 1.2,
          0.013 * l + 0.18};
}

// F = pi gamma R [exp(A h/R + B) + C], h floored at 0.
double spec_force(const Coefficients& k, double gamma, double h, double r) {
  const double gap = h > 0 ? h : 0;
  return kPi * gamma * r * (std::exp(k.a * gap / r + k.b) + k.c);
}

double spec_rupture(double volume, double beta) {
  return (1 + 0.5 * beta) * std::cbrt(volume);
}

enum class Geometry { sphere_sphere, sphere_wall };

dem::LiquidBridge::Params bridge_params(Geometry g, double v_star, double beta, double r,
                                        double gamma = kGamma) {
  const double volume = v_star * r * r * r;
  return {gamma,
          g == Geometry::sphere_sphere ? dem::MikamiCoefficients::sphere_sphere(v_star, beta)
                                       : dem::MikamiCoefficients::sphere_wall(v_star, beta),
          dem::rupture_distance_m(volume, beta)};
}

Coefficients spec_coefficients(Geometry g, double v_star, double beta) {
  return g == Geometry::sphere_sphere ? spec_sphere_sphere(v_star, beta)
                                      : spec_sphere_wall(v_star, beta);
}

const std::vector<double> kVolumeRatios = {1e-4, 1e-3, 4e-3, 0.01, 0.04, 0.1};
const std::vector<double> kContactAngles = {0, 20 * kDegree, 40 * kDegree};

// ---------------------------------------------------------------------------------------------
// The force law.

// The implementation evaluates exp(A h/R) * exp(B) instead of exp(A h/R + B): the two differ by
// a few ulps of the exponential (and C is added to it), so 1e-12 relative is ~1e3 ulps of margin
// while any wrong coefficient, sign, exponent or radius is off by far more.
TEST(LiquidBridge, ForceMatchesMikamiFormulaSphereSphereAndSphereWall) {
  for (Geometry g : {Geometry::sphere_sphere, Geometry::sphere_wall}) {
    for (double v_star : kVolumeRatios) {
      for (double beta : kContactAngles) {
        for (double r : {kRadius, 0.37e-3, 2.5e-3}) {
          const dem::LiquidBridge::Params p = bridge_params(g, v_star, beta, r);
          const Coefficients k = spec_coefficients(g, v_star, beta);
          const double rupture = spec_rupture(v_star * r * r * r, beta);
          for (double fraction : {0.0, 1e-6, 0.01, 0.1, 0.25, 0.5, 0.75, 0.9, 0.999, 1.0}) {
            const double h = fraction * rupture;
            const double expected = spec_force(k, kGamma, h, r);
            EXPECT_NEAR(dem::LiquidBridge::force_n(p, h, r) / expected, 1.0, 1e-12)
                << (g == Geometry::sphere_sphere ? "sphere-sphere" : "sphere-wall")
                << " V*=" << v_star << " beta=" << beta << " R=" << r << " h/h_r=" << fraction;
          }
        }
      }
    }
  }
}

// The pair kernel takes the force in two halves around a block of exponentials: with std::exp
// between them they are force_n to the bit, at a gap and at touching surfaces (where the exponent
// is floored at 0 and exp(0) = 1 gives the contact value).
TEST(LiquidBridge, TheTwoHalvesAroundTheExponentialAreTheForce) {
  for (double v_star : kVolumeRatios) {
    const dem::LiquidBridge::Params p = bridge_params(Geometry::sphere_sphere, v_star, 0, kRadius);
    for (double fraction : {-0.1, 0.0, 1e-6, 0.3, 1.0}) {
      const double h = fraction * p.rupture_distance_m;
      const double decay = std::exp(dem::LiquidBridge::decay_exponent(p, h, kRadius));
      EXPECT_EQ(dem::LiquidBridge::force_from_decay_n(p, decay, kRadius),
                dem::LiquidBridge::force_n(p, h, kRadius))
          << "V*=" << v_star << " h/h_r=" << fraction;
    }
  }
}

TEST(LiquidBridge, CoefficientsAreTheSpecRegression) {
  for (double v_star : kVolumeRatios) {
    for (double beta : kContactAngles) {
      const dem::MikamiCoefficients ss = dem::MikamiCoefficients::sphere_sphere(v_star, beta);
      const Coefficients ess = spec_sphere_sphere(v_star, beta);
      EXPECT_NEAR(ss.a / ess.a, 1, 1e-14) << v_star << " " << beta;
      EXPECT_NEAR(ss.b, ess.b, 1e-14) << v_star << " " << beta;
      EXPECT_NEAR(ss.c, ess.c, 1e-14) << v_star << " " << beta;
      const dem::MikamiCoefficients sw = dem::MikamiCoefficients::sphere_wall(v_star, beta);
      const Coefficients esw = spec_sphere_wall(v_star, beta);
      EXPECT_NEAR(sw.a / esw.a, 1, 1e-14) << v_star << " " << beta;
      EXPECT_NEAR(sw.b, esw.b, 1e-14) << v_star << " " << beta;
      EXPECT_NEAR(sw.c, esw.c, 1e-14) << v_star << " " << beta;
    }
  }
}

TEST(LiquidBridge, ForceIsLinearInSurfaceTension) {
  const dem::LiquidBridge::Params p1 =
      bridge_params(Geometry::sphere_sphere, 0.04, 0, kRadius, 0.072);
  const dem::LiquidBridge::Params p2 =
      bridge_params(Geometry::sphere_sphere, 0.04, 0, kRadius, 0.144);
  for (double h : {0.0, 1e-5, 1e-4}) {
    EXPECT_NEAR(
        dem::LiquidBridge::force_n(p2, h, kRadius) / dem::LiquidBridge::force_n(p1, h, kRadius),
        2.0, 1e-14);
  }
}

TEST(LiquidBridge, DecaysStrictlyAndStaysPositiveUpToRupture) {
  for (Geometry g : {Geometry::sphere_sphere, Geometry::sphere_wall}) {
    for (double v_star : kVolumeRatios) {
      for (double beta : kContactAngles) {
        const dem::LiquidBridge::Params p = bridge_params(g, v_star, beta, kRadius);
        const int samples = 200;
        double previous = dem::LiquidBridge::force_n(p, 0, kRadius);
        EXPECT_GT(previous, 0);
        for (int s = 1; s <= samples; ++s) {
          const double h = p.rupture_distance_m * s / samples;
          const double f = dem::LiquidBridge::force_n(p, h, kRadius);
          EXPECT_LT(f, previous) << "V*=" << v_star << " beta=" << beta << " h=" << h;
          EXPECT_GT(f, 0) << "V*=" << v_star << " beta=" << beta << " h=" << h;
          previous = f;
        }
      }
    }
  }
}

// While the particles overlap (h < 0) the bridge force is its value at h = 0 (docs/physics.md, Wet
// cohesion): it must not grow as exp(A h/R) with A < 0 would for h < 0.
TEST(LiquidBridge, OverlapUsesTheTouchingValue) {
  for (Geometry g : {Geometry::sphere_sphere, Geometry::sphere_wall}) {
    for (double v_star : {1e-3, 0.04}) {
      const dem::LiquidBridge::Params p = bridge_params(g, v_star, 20 * kDegree, kRadius);
      const double at_contact = dem::LiquidBridge::force_n(p, 0, kRadius);
      for (double h : {-1e-12, -1e-7, -1e-5, -0.01 * kRadius, -0.1 * kRadius}) {
        EXPECT_EQ(dem::LiquidBridge::force_n(p, h, kRadius), at_contact) << h;
      }
    }
  }
}

// docs/physics.md, Wet cohesion: at beta = 0, h = 0 and V* <= 0.01 the regression tends to the
// capillary limits 2 pi gamma R (two equal spheres) and 4 pi gamma R (sphere on a plane) within its
// ~10% accuracy. The ratios are printed and recorded as test properties.
TEST(LiquidBridge, PhysicalLimitsAtContact) {
  for (double v_star : {1e-4, 1e-3, 4e-3, 0.01}) {
    const dem::LiquidBridge::Params ss = bridge_params(Geometry::sphere_sphere, v_star, 0, kRadius);
    const dem::LiquidBridge::Params sw = bridge_params(Geometry::sphere_wall, v_star, 0, kRadius);
    const double ratio_ss =
        dem::LiquidBridge::force_n(ss, 0, kRadius) / (2 * kPi * kGamma * kRadius);
    const double ratio_sw =
        dem::LiquidBridge::force_n(sw, 0, kRadius) / (4 * kPi * kGamma * kRadius);
    std::printf("[ limits   ] V* = %-7g  F_ss/(2 pi gamma R) = %.4f  F_sw/(4 pi gamma R) = %.4f\n",
                v_star, ratio_ss, ratio_sw);
    char key[64];
    std::snprintf(key, sizeof key, "ratio_sphere_sphere_Vstar_%g", v_star);
    ::testing::Test::RecordProperty(key, std::to_string(ratio_ss));
    std::snprintf(key, sizeof key, "ratio_sphere_wall_Vstar_%g", v_star);
    ::testing::Test::RecordProperty(key, std::to_string(ratio_sw));
    EXPECT_NEAR(ratio_ss, 1.0, 0.10) << "V*=" << v_star;
    EXPECT_NEAR(ratio_sw, 1.0, 0.10) << "V*=" << v_star;
  }
}

TEST(LiquidBridge, RuptureDistanceIsLian) {
  for (double volume : {1e-13, 4e-11, 1e-10}) {
    for (double beta : kContactAngles) {
      EXPECT_NEAR(
          dem::rupture_distance_m(volume, beta) / ((1 + 0.5 * beta) * std::pow(volume, 1.0 / 3)),
          1.0, 1e-14);
    }
  }
  // Lian's factor (1 + beta/2) with beta in radians, checked on one number: V = 1e-9 m^3 (cube
  // root 1 mm), beta = 40 deg = 0.6981 rad -> 1.3491 mm.
  EXPECT_NEAR(dem::rupture_distance_m(1e-9, 40 * kDegree), 1.3490658503988659e-3, 1e-15);
  // The configuration's rupture distance uses the same formula, and is 0 when dry.
  dem::LiquidConfig liquid;
  liquid.surface_tension_n_m = kGamma;
  liquid.contact_angle_rad = 20 * kDegree;
  liquid.bridge_volume_m3 = 0.04 * kRadius * kRadius * kRadius;
  liquid.reference_radius_m = kRadius;
  EXPECT_NEAR(liquid.rupture_distance_m() / spec_rupture(liquid.bridge_volume_m3, 20 * kDegree), 1,
              1e-14);
  liquid.surface_tension_n_m = 0;
  EXPECT_EQ(liquid.rupture_distance_m(), 0);
}

// The seed prints A = -1.1 V*^(+0.53) and B's ln coefficient as -0.0019. With those the decay
// length R/|A| is R/(1.1 V*^0.53) ~ 5 R at V* = 0.04, far longer than the rupture distance
// (0.34 R): the bridge would still pull with ~94% of its contact force when it snaps. The
// implemented (original) regression has A = -1.1 V*^(-0.53) ~ -6.1 and decays to ~16% at rupture.
TEST(LiquidBridge, SeedMisprintWouldNotDecayImplementedLawDoes) {
  const double v_star = 0.04;
  const dem::MikamiCoefficients k = dem::MikamiCoefficients::sphere_sphere(v_star, 0);
  EXPECT_LT(k.a, 0);
  EXPECT_NEAR(k.a, -1.1 * std::pow(v_star, -0.53), 1e-12);
  EXPECT_LT(k.a, -1.0);  // the misprint's A is about -0.2
  // B's ln coefficient is -0.019, not -0.0019.
  EXPECT_NEAR(k.b, -0.019 * std::log(v_star) + 0.48, 1e-14);
  EXPECT_GT(std::abs(k.b - (-0.0019 * std::log(v_star) + 0.48)), 0.05);

  const dem::LiquidBridge::Params p = bridge_params(Geometry::sphere_sphere, v_star, 0, kRadius);
  const double ratio = dem::LiquidBridge::force_n(p, p.rupture_distance_m, kRadius) /
                       dem::LiquidBridge::force_n(p, 0, kRadius);
  const Coefficients misprint{-1.1 * std::pow(v_star, +0.53), -0.0019 * std::log(v_star) + 0.48,
                              0.0042 * std::log(v_star) + 0.078};
  const double misprint_ratio = spec_force(misprint, kGamma, p.rupture_distance_m, kRadius) /
                                spec_force(misprint, kGamma, 0, kRadius);
  std::printf(
      "[ misprint ] V* = 0.04: F(h_r)/F(0) = %.4f implemented, %.4f with the seed's misprint\n",
      ratio, misprint_ratio);
  ::testing::Test::RecordProperty("rupture_over_contact_implemented", std::to_string(ratio));
  ::testing::Test::RecordProperty("rupture_over_contact_misprint", std::to_string(misprint_ratio));
  EXPECT_LT(ratio, 0.7);
  EXPECT_GT(misprint_ratio, 0.9);  // documents why the misprint is rejected

  // Same for the wall regression (A = -1.9 V*^-0.51).
  const dem::LiquidBridge::Params w = bridge_params(Geometry::sphere_wall, v_star, 0, kRadius);
  EXPECT_LT(w.coefficients.a, -1.0);
  EXPECT_LT(dem::LiquidBridge::force_n(w, w.rupture_distance_m, kRadius) /
                dem::LiquidBridge::force_n(w, 0, kRadius),
            0.7);
}

// ---------------------------------------------------------------------------------------------
// The squeeze film.

double spec_squeeze(double eta, double r_star, double v_n, double h, double h_min) {
  return -6 * kPi * eta * r_star * r_star * v_n / std::max(h, h_min);
}

TEST(SqueezeFilm, MatchesReynoldsLubricationForce) {
  const dem::SqueezeFilm::Params p{1e-3, 2e-5};
  for (double r_star : {0.5e-3, 1e-3, 1.12e-3}) {
    for (double v : {-0.3, -1e-3, 2e-4, 0.05}) {
      for (double h : {2e-5, 2.0001e-5, 5e-5, 3e-4, 1e-3}) {
        EXPECT_NEAR(dem::SqueezeFilm::normal_force_n(p, h, r_star, v) /
                        spec_squeeze(1e-3, r_star, v, h, 2e-5),
                    1.0, 1e-14)
            << r_star << " " << v << " " << h;
      }
    }
  }
}

TEST(SqueezeFilm, BoundedAtAndBelowMinimumGap) {
  const dem::SqueezeFilm::Params p{1e-3, 2e-5};
  const double r_star = 0.5e-3, v = -0.01;
  const double at_floor = spec_squeeze(1e-3, r_star, v, 2e-5, 2e-5);
  for (double h : {2e-5, 1e-5, 1e-9, 0.0, -1e-9, -1e-5}) {
    EXPECT_NEAR(dem::SqueezeFilm::normal_force_n(p, h, r_star, v), at_floor,
                1e-15 * std::abs(at_floor))
        << h;
    EXPECT_TRUE(std::isfinite(dem::SqueezeFilm::normal_force_n(p, h, r_star, v)));
  }
  // Above the floor it falls as 1/h.
  EXPECT_NEAR(dem::SqueezeFilm::normal_force_n(p, 4e-5, r_star, v) / at_floor, 0.5, 1e-14);
}

TEST(SqueezeFilm, OpposesNormalMotion) {
  const dem::SqueezeFilm::Params p{1e-3, 2e-5};
  // v_n > 0: separating -> force on i along n is negative (pulls back); approaching -> pushes.
  EXPECT_LT(dem::SqueezeFilm::normal_force_n(p, 1e-4, 1e-3, +1e-3), 0);
  EXPECT_GT(dem::SqueezeFilm::normal_force_n(p, 1e-4, 1e-3, -1e-3), 0);
  EXPECT_EQ(dem::SqueezeFilm::normal_force_n(p, 1e-4, 1e-3, 0), 0);
  // Odd in v_n.
  EXPECT_EQ(dem::SqueezeFilm::normal_force_n(p, 1e-4, 1e-3, 0.02),
            -dem::SqueezeFilm::normal_force_n(p, 1e-4, 1e-3, -0.02));
}

TEST(SqueezeFilm, VanishesWithoutViscosity) {
  const dem::SqueezeFilm::Params p{0, 2e-5};
  for (double h : {-1e-6, 0.0, 1e-5, 1e-4}) {
    EXPECT_EQ(dem::SqueezeFilm::normal_force_n(p, h, 1e-3, 0.5), 0) << h;
  }
}

TEST(SqueezeFilm, DampingCoefficientIsTheFloorSlope) {
  const dem::SqueezeFilm::Params p{1e-3, 2e-5};
  const double r_star = 0.5e-3;
  EXPECT_NEAR(dem::SqueezeFilm::damping_coefficient_n_s_m(p, r_star) /
                  (6 * kPi * 1e-3 * r_star * r_star / 2e-5),
              1, 1e-14);
  // c is the force per unit speed at the floor.
  EXPECT_NEAR(-dem::SqueezeFilm::normal_force_n(p, 0, r_star, 1) /
                  dem::SqueezeFilm::damping_coefficient_n_s_m(p, r_star),
              1, 1e-14);
}

// The combined normal force of a live bridge: attraction (negative along n) plus, when viscous,
// the squeeze film; the inviscid model ignores the speed.
TEST(LiquidBridge, PendularBridgeCombinesAttractionAndSqueezeFilm) {
  dem::PendularBridges<true>::Params viscous;
  viscous.bridge = bridge_params(Geometry::sphere_sphere, 0.04, 0, kRadius);
  viscous.film = {1e-3, 2e-5};
  dem::PendularBridges<false>::Params inviscid;
  inviscid.bridge = viscous.bridge;
  inviscid.film = viscous.film;
  const double r_star = 0.5 * kRadius;
  for (double h : {-1e-7, 0.0, 1e-5, 1e-4, 3e-4}) {
    for (double v : {-0.01, 0.0, 0.004}) {
      const double attraction = spec_force(spec_sphere_sphere(0.04, 0), kGamma, h, kRadius);
      const double film = spec_squeeze(1e-3, r_star, v, h, 2e-5);
      const double total =
          dem::PendularBridges<true>::normal_force_n(viscous, h, kRadius, r_star, v);
      EXPECT_NEAR(total, -attraction + film, 1e-12 * attraction) << h << " " << v;
      EXPECT_NEAR(dem::PendularBridges<false>::normal_force_n(inviscid, h, kRadius, r_star, v),
                  -attraction, 1e-12 * attraction)
          << h << " " << v;
    }
  }
}

}  // namespace
