// Pendular liquid bridge (docs/physics.md, Wet cohesion; Mikami, Kamiya and Horio, Chem. Eng. Sci.
// 53, 1998, eqs. 1-4 of the seed; rupture by Lian, Thornton and Adams 1993, eq. 5).
//
//   F_lb = pi gamma R [exp(A h/R + B) + C]       attractive, along the line of centres, N
//   sphere-sphere: A = -1.1 V*^-0.53
//                  B = (-0.34 ln V* - 0.96) beta^2 - 0.019 ln V* + 0.48
//                  C = 0.0042 ln V* + 0.078
//   sphere-wall:   A = -1.9 V*^-0.51
//                  B = (-0.016 ln V* - 0.76) beta^2 - 0.012 ln V* + 1.2
//                  C = 0.013 ln V* + 0.18
//   h_rupture = (1 + 0.5 beta) V^(1/3)                                           m
// with V* = V/R^3, beta the contact angle in radians, h the surface gap (m; h < 0, overlapping,
// uses h = 0), gamma the surface tension (N/m). The seed prints A's exponent as +0.53 and B's
// ln coefficient as -0.0019: transcription slips (with them the force hardly decays before
// rupture); the original regression and other implementations use -0.53 and -0.019, as here.
// For two unequal spheres R = 2R* (R for equal spheres, the regression's case); for a wall R is
// the particle's radius. The regression was fitted for small contact angles: at beta > 0 and
// small V* it does not follow cos beta (docs/physics.md gives the range we accept and warn on).
#pragma once

#include <cmath>
#include <numbers>

namespace dem {

struct MikamiCoefficients {
  double a = 0, b = 0, c = 0;  // dimensionless A, B, C

  static MikamiCoefficients sphere_sphere(double volume_ratio, double contact_angle_rad) {
    const double ln_v = std::log(volume_ratio);
    const double beta2 = contact_angle_rad * contact_angle_rad;
    return {-1.1 * std::pow(volume_ratio, -0.53),
            (-0.34 * ln_v - 0.96) * beta2 - 0.019 * ln_v + 0.48, 0.0042 * ln_v + 0.078};
  }

  static MikamiCoefficients sphere_wall(double volume_ratio, double contact_angle_rad) {
    const double ln_v = std::log(volume_ratio);
    const double beta2 = contact_angle_rad * contact_angle_rad;
    return {-1.9 * std::pow(volume_ratio, -0.51),
            (-0.016 * ln_v - 0.76) * beta2 - 0.012 * ln_v + 1.2, 0.013 * ln_v + 0.18};
  }
};

inline double rupture_distance_m(double bridge_volume_m3, double contact_angle_rad) {
  return (1 + 0.5 * contact_angle_rad) * std::cbrt(bridge_volume_m3);
}

struct LiquidBridge {
  struct Params {
    double surface_tension_n_m = 0;
    // Evaluated at the scene's nominal radius: exact for mono-disperse scenes (docs/physics.md).
    MikamiCoefficients coefficients;
    double rupture_distance_m = 0;
    double exp_b = 0;  // exp(B): touching surfaces (h <= 0) need no exponential per step

    Params() = default;
    Params(double surface_tension, MikamiCoefficients k, double rupture)
        : surface_tension_n_m(surface_tension),
          coefficients(k),
          rupture_distance_m(rupture),
          exp_b(std::exp(k.b)) {}
  };

  // Magnitude of the attraction at surface gap gap_m for bridge radius radius_m (2R* or R), N.
  static double force_n(const Params& p, double gap_m, double radius_m) {
    if (gap_m <= 0) return contact_force_n(p, radius_m);
    return attraction_n(p, std::exp(p.coefficients.a * gap_m / radius_m) * p.exp_b, radius_m);
  }

  // The same at touching or overlapping surfaces (h <= 0), N.
  static double contact_force_n(const Params& p, double radius_m) {
    return attraction_n(p, p.exp_b, radius_m);
  }

  // force_n in two halves around its exponential, for a loop that takes the exponentials of a
  // whole block of bridges at once: the exponent A h/R (h floored at 0, where exp(0) = 1 gives the
  // contact value), then the force from decay = exp(exponent), N.
  static double decay_exponent(const Params& p, double gap_m, double radius_m) {
    return p.coefficients.a * (gap_m > 0 ? gap_m : 0) / radius_m;
  }
  static double force_from_decay_n(const Params& p, double decay, double radius_m) {
    return attraction_n(p, decay * p.exp_b, radius_m);
  }

 private:
  // pi gamma R [shape + C] with shape = exp(A h/R + B).
  static double attraction_n(const Params& p, double shape, double radius_m) {
    return std::numbers::pi * p.surface_tension_n_m * radius_m * (shape + p.coefficients.c);
  }
};

}  // namespace dem
