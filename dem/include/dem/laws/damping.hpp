// Restitution-based damping shared by the contact laws.
#pragma once

#include <cmath>
#include <numbers>

namespace dem {

// Damping ratio of a linear oscillator whose rebound velocity is e times its approach velocity:
// zeta = -ln e / sqrt(ln^2 e + pi^2) (docs/physics.md, Contact; the beta of the Hertz-Mindlin
// dashpot is -zeta). Dimensionless, in [0, 1) for e in (0, 1].
inline double damping_ratio_from_restitution(double restitution) {
  const double log_e = std::log(restitution);
  return -log_e / std::sqrt(log_e * log_e + std::numbers::pi * std::numbers::pi);
}

}  // namespace dem
