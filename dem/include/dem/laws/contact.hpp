// One contact evaluated from its geometry and kinematics, composed at compile time from a contact
// law (HertzMindlin, LinearSpringDashpot, WaltonBraun), a rolling model and a tangential model
// (Coulomb friction, or none).
// Pure: the engine's pair and wall loops call it, and tests call it without an engine.
#pragma once

#include "dem/laws/contact_stiffness.hpp"
#include "dem/laws/tangential_friction.hpp"
#include "dem/vec3.hpp"

namespace dem {

struct ContactGeometry {
  Vec3 normal;           // unit vector from body j (or the wall) to particle i
  double overlap_m = 0;  // > 0 in contact
  double lever_i_m = 0;  // centre of i to contact point (its radius)
  double lever_j_m = 0;  // centre of j to contact point; 0 for a wall
  double effective_radius_m =
      0;  // R* = R_i R_j / (R_i + R_j), R for a wall (docs/physics.md, Contact)
  double effective_mass_kg = 0;  // m* = m_i m_j / (m_i + m_j), m for a wall
};

struct ContactMotion {
  Vec3 velocity_i, velocity_j;  // centre velocities, m/s (0 for a wall)
  Vec3 spin_i, spin_j;          // angular velocities, rad/s (0 for a wall)
};

template <class Law, class Rolling, class Friction = CoulombFriction>
struct ContactParams {
  static_assert(Friction::enabled || !Rolling::enabled,
                "rolling resistance acts on spins that only friction starts");
  typename Law::Params law;
  double friction_coefficient = 0;
  typename Rolling::Params rolling;
};

struct ContactResult {
  Vec3 force_on_i;   // N; particle j receives the opposite
  Vec3 torque_on_i;  // N m
  Vec3 torque_on_j;  // N m
  double normal_force_n = 0;
};

// The law at the contact's overlap; a law with history (Law::has_history) reads and updates the
// contact's largest overlap so far, max_overlap_m, which the others leave alone.
template <class Law>
inline ContactStiffness contact_stiffness(const typename Law::Params& p, const ContactGeometry& g,
                                          double& max_overlap_m) {
  if constexpr (Law::has_history) {
    return Law::evaluate(p, g.overlap_m, g.effective_radius_m, g.effective_mass_kg, max_overlap_m);
  } else {
    return Law::evaluate(p, g.overlap_m, g.effective_radius_m, g.effective_mass_kg);
  }
}

// max_overlap_m: the contact's history for a law that has one (m), ignored otherwise.
template <class Law, class Rolling, class Friction>
inline ContactResult evaluate_contact(const ContactGeometry& g, const ContactMotion& m,
                                      const ContactParams<Law, Rolling, Friction>& p,
                                      double time_step_s, Vec3& tangential_displacement_m,
                                      double& max_overlap_m) {
  const Vec3& n = g.normal;
  if constexpr (!Friction::enabled) {
    // The spins' part of the relative velocity is tangential: the normal speed needs none.
    const double normal_speed = dot(m.velocity_i - m.velocity_j, n);
    const ContactStiffness k = contact_stiffness<Law>(p.law, g, max_overlap_m);
    const double normal_force = k.normal_elastic_force_n - k.normal_damping_n_s_m * normal_speed;
    return {normal_force * n, {}, {}, normal_force};
  }
  // Velocity of i's surface relative to j's at the contact point.
  const Vec3 relative =
      (m.velocity_i - m.velocity_j) - cross(g.lever_i_m * m.spin_i + g.lever_j_m * m.spin_j, n);
  const double normal_speed = dot(relative, n);
  const Vec3 tangential_velocity = relative - normal_speed * n;

  const ContactStiffness k = contact_stiffness<Law>(p.law, g, max_overlap_m);
  const double normal_force = k.normal_elastic_force_n - k.normal_damping_n_s_m * normal_speed;
  const Vec3 tangential = tangential_friction_force(
      tangential_displacement_m, n, tangential_velocity, time_step_s, k.tangential_stiffness_n_m,
      k.tangential_damping_n_s_m, p.friction_coefficient, normal_force);

  ContactResult r;
  r.force_on_i = normal_force * n + tangential;
  r.normal_force_n = normal_force;
  // The tangential force acts at the contact point, -lever_i n from i and +lever_j n from j.
  const Vec3 n_cross_t = cross(n, tangential);
  r.torque_on_i = -g.lever_i_m * n_cross_t;
  r.torque_on_j = -g.lever_j_m * n_cross_t;
  if constexpr (Rolling::enabled) {
    const Vec3 rolling =
        Rolling::torque_on_i(p.rolling, n, m.spin_i - m.spin_j, g.effective_radius_m, normal_force);
    r.torque_on_i += rolling;
    r.torque_on_j -= rolling;
  }
  return r;
}

// A contact of a law without history.
template <class Law, class Rolling, class Friction>
inline ContactResult evaluate_contact(const ContactGeometry& g, const ContactMotion& m,
                                      const ContactParams<Law, Rolling, Friction>& p,
                                      double time_step_s, Vec3& tangential_displacement_m) {
  static_assert(!Law::has_history, "a law with history needs the contact's largest overlap");
  double unused_history_m = 0;
  return evaluate_contact(g, m, p, time_step_s, tangential_displacement_m, unused_history_m);
}

}  // namespace dem
