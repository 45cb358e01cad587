// Cohesion models, chosen at compile time: a dry scene compiles NoCohesion and its pair loop has
// no bridge state, no extra range and no branch on cohesion; a wet scene compiles
// PendularBridges<true> (bridge and squeeze film) or PendularBridges<false> (inviscid liquid).
#pragma once

#include "dem/laws/liquid_bridge.hpp"
#include "dem/laws/squeeze_film.hpp"

namespace dem {

struct NoCohesion {
  static constexpr bool enabled = false;
  struct Params {};
};

template <bool Viscous>
struct PendularBridges {
  static constexpr bool enabled = true;
  static constexpr bool viscous = Viscous;
  struct Params {
    LiquidBridge::Params bridge;
    SqueezeFilm::Params film;
  };

  // The bridge's life (docs/physics.md, Wet cohesion; rupture by Lian, Thornton and Adams 1993): it
  // forms when the surfaces touch (h <= 0, tangency included) and lives until the gap exceeds the
  // rupture distance. An existing bridge, or surfaces that touch, may hold one; the gap then
  // decides.
  static bool may_hold_bridge(bool bridged, bool surfaces_touch) {
    return bridged || surfaces_touch;
  }
  static bool ruptured(const Params& p, double gap_m) {
    return gap_m > p.bridge.rupture_distance_m;
  }

  // Mikami, Kamiya and Horio (1998) fit the bridge between equal spheres of radius R; unequal
  // spheres are read at R = 2 R* (R* = R_i R_j / (R_i + R_j), which is R for equal ones), a wall at
  // R_i.
  static double pair_bridge_radius_m(double effective_radius_m) { return 2 * effective_radius_m; }

  // Normal force on i along n (from j to i) of a live bridge at surface gap h, N: the attraction
  // and, when viscous, the squeeze film.
  static double normal_force_n(const Params& p, double gap_m, double bridge_radius_m,
                               double effective_radius_m, double normal_speed_m_s) {
    double force = -LiquidBridge::force_n(p.bridge, gap_m, bridge_radius_m);
    if constexpr (Viscous) {
      force += SqueezeFilm::normal_force_n(p.film, gap_m, effective_radius_m, normal_speed_m_s);
    }
    return force;
  }

  // normal_force_n in two halves around the bridge's exponential (LiquidBridge::decay_exponent):
  // the exponent, then the force from decay = exp(exponent).
  static double decay_exponent(const Params& p, double gap_m, double bridge_radius_m) {
    return LiquidBridge::decay_exponent(p.bridge, gap_m, bridge_radius_m);
  }
  static double normal_force_from_decay_n(const Params& p, double decay, double gap_m,
                                          double bridge_radius_m, double effective_radius_m,
                                          double normal_speed_m_s) {
    double force = -LiquidBridge::force_from_decay_n(p.bridge, decay, bridge_radius_m);
    if constexpr (Viscous) {
      force += SqueezeFilm::normal_force_n(p.film, gap_m, effective_radius_m, normal_speed_m_s);
    }
    return force;
  }

  // The same for touching or overlapping surfaces (h <= 0): the bridge at its contact value and
  // the film at h_min, with no branch on the gap.
  static double touching_normal_force_n(const Params& p, double bridge_radius_m,
                                        double effective_radius_m, double normal_speed_m_s) {
    double force = -LiquidBridge::contact_force_n(p.bridge, bridge_radius_m);
    if constexpr (Viscous) {
      force += SqueezeFilm::contact_force_n(p.film, effective_radius_m, normal_speed_m_s);
    }
    return force;
  }
};

}  // namespace dem
