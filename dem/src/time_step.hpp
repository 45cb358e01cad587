// The time step selector of docs/physics.md, Time step.
#pragma once

#include "dem/scene.hpp"

namespace dem {

// Rayleigh time t_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766) of the smallest particle
// (Hertz-Mindlin), or the contact time pi sqrt(m*/k_n) of two of the smallest particles
// (linear spring-dashpot; for Walton-Braun with its unloading k2 = k1/e^2, e the smaller of the
// pair and wall restitutions), s.
double reference_time_s(const Scene& scene);

}  // namespace dem
