// Helpers of the wet-cohesion verification tests: the specification's liquid-bridge and
// squeeze-film formulas typed in again from docs/physics.md, Wet cohesion (independent of
// dem/laws/*.hpp), a wet configuration on the reference material, and kinematic driving of
// particles.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>

#include "dem/system.hpp"
#include "dem/vec3.hpp"
#include "verification_support.hpp"

namespace verification::wet {

inline constexpr double kSurfaceTension = 0.072;    // water, N/m
inline constexpr double kVolumeRatio = 0.04;        // V/R^3
inline constexpr double kViscosity = 1e-3;          // water, Pa s
inline constexpr double kMinGap = kDiameter / 100;  // the specification default h_min, m

inline double bridge_volume(double radius_m = kRadius) {
  return kVolumeRatio * radius_m * radius_m * radius_m;
}

// h_rupture = (1 + 0.5 beta) V^(1/3) (Lian et al.).
inline double rupture_distance(double beta = 0, double volume_m3 = bridge_volume()) {
  return (1 + 0.5 * beta) * std::cbrt(volume_m3);
}

struct Mikami {
  double a, b, c;
};

// docs/physics.md, Wet cohesion, beta in radians.
inline Mikami sphere_sphere(double v_star = kVolumeRatio, double beta = 0) {
  const double l = std::log(v_star);
  return {-1.1 * std::pow(v_star, -0.53), (-0.34 * l - 0.96) * beta * beta - 0.019 * l + 0.48,
          0.0042 * l + 0.078};
}
inline Mikami sphere_wall(double v_star = kVolumeRatio, double beta = 0) {
  const double l = std::log(v_star);
  return {-1.9 * std::pow(v_star, -0.51), (-0.016 * l - 0.76) * beta * beta - 0.012 * l + 1.2,
          0.013 * l + 0.18};
}

// Attraction pi gamma R [exp(A h/R + B) + C], h floored at 0, N.
inline double bridge_force(const Mikami& k, double gamma, double gap_m, double radius_m) {
  const double h = std::max(gap_m, 0.0);
  return std::numbers::pi * gamma * radius_m * (std::exp(k.a * h / radius_m + k.b) + k.c);
}

// Work of the attraction from h = 0 to h: pi gamma R [(R/A) e^B (e^(A h/R) - 1) + C h], J.
inline double bridge_work(const Mikami& k, double gamma, double gap_m, double radius_m) {
  return std::numbers::pi * gamma * radius_m *
         (radius_m / k.a * std::exp(k.b) * (std::exp(k.a * gap_m / radius_m) - 1) + k.c * gap_m);
}

// Squeeze film on i along n (from j to i): -6 pi eta R*^2 v_n / max(h, h_min), N.
inline double squeeze_force(double eta, double effective_radius_m, double normal_speed_m_s,
                            double gap_m, double min_gap_m = kMinGap) {
  return -6 * std::numbers::pi * eta * effective_radius_m * effective_radius_m * normal_speed_m_s /
         std::max(gap_m, min_gap_m);
}

// int dh / max(h, h_min) from h_a to h_b (both >= 0, either order: the sign follows), -.
inline double inverse_gap_integral(double h_a, double h_b, double min_gap_m = kMinGap) {
  auto primitive = [min_gap_m](double h) {
    return h <= min_gap_m ? h / min_gap_m : 1 + std::log(h / min_gap_m);
  };
  return primitive(h_b) - primitive(h_a);
}

// The reference material (Hertz), no gravity, wet with the given liquid; V* evaluated at kRadius.
inline dem::SystemConfig wet_config(double time_step_s, const dem::Box& domain,
                                    double gamma = kSurfaceTension, double viscosity = 0,
                                    double beta = 0) {
  dem::SystemConfig c = base_config(dem::ContactModel::hertz_mindlin, time_step_s, domain);
  c.liquid.surface_tension_n_m = gamma;
  c.liquid.contact_angle_rad = beta;
  c.liquid.bridge_volume_m3 = bridge_volume();
  c.liquid.reference_radius_m = kRadius;
  c.liquid.viscosity_pa_s = viscosity;
  c.liquid.min_gap_m = kMinGap;
  return c;
}

// Sets particle i's velocity so that, after the first half kick of the next velocity-Verlet step
// (v += dt/2 F/m with the force of the last evaluation, gravity off), it moves at exactly v
// during the drift and the force kernel sees exactly v: the motion is kinematically imposed.
inline void impose_velocity(dem::ParticleSystem& s, std::size_t i, const dem::Vec3& v) {
  const dem::ParticleState p = s.particle(i);
  const double dt = s.config().time_step_s;
  s.set_velocity(i, v - (0.5 * dt / p.mass_kg) * p.force_n);
}

}  // namespace verification::wet
