// The liquid bridge a particle holds to the outlet's lip: the sphere-wall bridge of
// liquid_bridge.hpp scaled from a plane to the lip's curvature (docs/physics.md, Wet cohesion,
// "Bridges to the outlet's lip").
//
//   F_lip = F_plane(R) sqrt(rho / (R + rho)) = F_plane(R) / sqrt(1 + R kappa)        N
//
// with R the particle radius (m), rho the lip's radius of curvature (m) and kappa = 1/rho (1/m).
// The Derjaguin approximation gives the force between two curved bodies at contact as the
// flat-flat interaction times 2 pi R_eff, with R_eff = 1/sqrt(det(K_1 + K_2)) from the bodies'
// curvature tensors (Derjaguin 1934, Kolloid-Z. 69:155; White 1983, J. Colloid Interface Sci.
// 95:286). It gives the capillary bridge's 4 pi gamma R* cos(beta) for two spheres (R* = R/2)
// and a sphere on a plane (R* = R); a sphere on a straight lip, a cylinder of radius rho with its
// axis along y, has principal curvatures (1/R + 1/rho, 1/R), so R_eff = R sqrt(rho / (R + rho)):
// the plane's force times that root. A sharp lip (rho -> 0, kappa infinite) holds no bridge; a
// plane's (kappa = 0) is unchanged. The rupture distance is left the plane's: Lian et al.'s
// h_rupture depends on the bridge volume, which the lip does not change.
#pragma once

#include <cmath>

namespace dem {

// F_lip / F_plane for a particle of radius R (m) on a lip of curvature kappa (1/m), in [0, 1].
inline double lip_bridge_factor(double radius_m, double lip_curvature_1_m) {
  return 1 / std::sqrt(1 + radius_m * lip_curvature_1_m);
}

}  // namespace dem
