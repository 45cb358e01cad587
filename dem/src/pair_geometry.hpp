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

// The position and radius columns, read through pointers the pair loops hold in registers: the
// loops store bytes (a pair's touching and bridge flags), which C++ lets alias anything, and
// through the vectors every such store would make the compiler reload each column's address.
struct PositionColumns {
  const double* x;
  const double* y;
  const double* z;
  const double* radius;
  explicit PositionColumns(const ParticleStore& p)
      : x(p.x.data()), y(p.y.data()), z(p.z.data()), radius(p.radius.data()) {}
};

// Particle i's position and radius, read once for all its pairs.
struct PairOrigin {
  double x, y, z, radius;
  PairOrigin(const PositionColumns& c, std::size_t i)
      : x(c.x[i]), y(c.y[i]), z(c.z[i]), radius(c.radius[i]) {}
};

// image: how many periods L_y along y j's image is shifted (dy = y_i - y_j + image L_y); L_y is 0
// when y is not periodic.
inline PairSeparation pair_separation(const PairOrigin& i, const PositionColumns& c, std::int32_t j,
                                      std::int8_t image, double periodic_length_y_m) {
  PairSeparation s;
  s.dx = i.x - c.x[j];
  s.dy = i.y - c.y[j] + image * periodic_length_y_m;
  s.dz = i.z - c.z[j];
  s.distance2 = s.dx * s.dx + s.dy * s.dy + s.dz * s.dz;
  s.contact_distance = i.radius + c.radius[j];
  return s;
}

inline PairSeparation pair_separation(const ParticleStore& p, std::size_t i, std::int32_t j,
                                      std::int8_t image, double periodic_length_y_m) {
  const PositionColumns columns(p);
  return pair_separation(PairOrigin(columns, i), columns, j, image, periodic_length_y_m);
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
