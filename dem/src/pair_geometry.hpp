// The geometry of one listed pair, in one place: the separation of i from j's periodic image, and
// from it the contact geometry the force laws take. The pair loops, the stretched-bridge pass and
// the overlap statistics all read a pair through these two functions.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "dem/laws/contact.hpp"
#include "particle_store.hpp"

namespace dem {

struct PairSeparation {
  double dx = 0, dy = 0, dz = 0;  // x_i - x_j, j taken at its periodic image, m
  double distance2 = 0;           // |x_i - x_j|^2, m^2
  double contact_distance = 0;    // R_i + R_j, m

  // Surfaces overlap (exact tangency is not a contact: its force is zero).
  bool touching() const { return distance2 < contact_distance * contact_distance; }
  // Surfaces touch or overlap (h <= 0): what forms a liquid bridge.
  bool at_or_inside_contact() const { return distance2 <= contact_distance * contact_distance; }
};

// image: how many periods L_y along y j's image is shifted (dy = y_i - y_j + image L_y); L_y is 0
// when y is not periodic.
inline PairSeparation pair_separation(const ParticleStore& p, std::size_t i, std::int32_t j,
                                      std::int8_t image, double periodic_length_y_m) {
  PairSeparation s;
  s.dx = p.x[i] - p.x[j];
  s.dy = p.y[i] - p.y[j] + image * periodic_length_y_m;
  s.dz = p.z[i] - p.z[j];
  s.distance2 = s.dx * s.dx + s.dy * s.dy + s.dz * s.dz;
  s.contact_distance = p.radius[i] + p.radius[j];
  return s;
}

// The contact geometry of a separated (or touching) pair at distance `distance` (the square root
// of s.distance2, computed once by the caller): unit normal from j to i, overlap R_i + R_j - r
// (negative: the surface gap), levers, reduced radius R* = R_i R_j / (R_i + R_j) and reduced mass
// m* = m_i m_j / (m_i + m_j) (docs/physics.md, Contact).
inline ContactGeometry pair_contact_geometry(const PairSeparation& s, double distance,
                                             double radius_i_m, double radius_j_m, double mass_i_kg,
                                             double mass_j_kg) {
  const double inv_distance = 1 / distance;
  ContactGeometry g;
  g.normal = {s.dx * inv_distance, s.dy * inv_distance, s.dz * inv_distance};
  g.overlap_m = s.contact_distance - distance;
  g.lever_i_m = radius_i_m;
  g.lever_j_m = radius_j_m;
  g.effective_radius_m = radius_i_m * radius_j_m / s.contact_distance;
  g.effective_mass_kg = mass_i_kg * mass_j_kg / (mass_i_kg + mass_j_kg);
  return g;
}

}  // namespace dem
