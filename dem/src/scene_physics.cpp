// What a scene implies: a particle's mass, the time step, the bridges' rupture distance, the
// viscous step limit, the presets' fractions, the bin's capacity and the neighbour grid's size.
#include <cmath>
#include <limits>
#include <numbers>

#include "dem/laws/liquid_bridge.hpp"
#include "dem/laws/squeeze_film.hpp"
#include "dem/scene.hpp"
#include "fill.hpp"
#include "scene_schema.hpp"
#include "time_step.hpp"

namespace dem {

using scene_schema::kLinearShareOfHertzFraction;
using scene_schema::kMaxHertzTimeStepFraction;
using scene_schema::kMaxLinearTimeStepFraction;
using scene_schema::preset_of;

double particle_mass_kg(const Scene& scene) {
  const double d = scene.particles.diameter_m;
  return scene.particles.density_kg_m3 * std::numbers::pi * d * d * d / 6;
}

double time_step_s(const Scene& scene) {
  return scene.numerics.time_step_fraction * reference_time_s(scene);
}

double bridge_rupture_distance_m(const Scene& scene) {
  if (!scene.liquid.wet) return 0;
  return rupture_distance_m(scene.liquid.bridge_volume_m3(0.5 * scene.particles.diameter_m),
                            scene.liquid.contact_angle_deg * std::numbers::pi / 180);
}

double viscous_time_step_limit_s(const Scene& scene) {
  if (!scene.liquid.wet || scene.liquid.viscosity_pa_s == 0) {
    return std::numeric_limits<double>::infinity();
  }
  const double r = 0.5 * scene.particles.diameter_m * (1 - scene.particles.diameter_spread);
  const double m = scene.particles.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const SqueezeFilm::Params film{scene.liquid.viscosity_pa_s, scene.liquid.min_gap_m};
  // Particle-particle: m* = m/2, R* = R/2. Particle-wall: m* = m, R* = R (the tighter one).
  const double pair = 0.5 * m / SqueezeFilm::damping_coefficient_n_s_m(film, 0.5 * r);
  const double wall = m / SqueezeFilm::damping_coefficient_n_s_m(film, r);
  return std::min(pair, wall);
}

double preset_time_step_fraction(Fidelity fidelity, ContactModel model) {
  const double hertz = preset_of(fidelity).hertz_time_step_fraction;
  return model == ContactModel::hertz_mindlin ? hertz : hertz * kLinearShareOfHertzFraction;
}

const char* to_string(Fidelity fidelity) {
  return preset_of(fidelity).name;
}

const char* time_step_fraction_source(const Scene& scene) {
  return scene.numerics.time_step_fraction ==
                 preset_time_step_fraction(scene.fidelity, scene.material.contact_model)
             ? "fidelity"
             : "scene";
}

double max_time_step_fraction(ContactModel model) {
  return model == ContactModel::hertz_mindlin ? kMaxHertzTimeStepFraction
                                              : kMaxLinearTimeStepFraction;
}

std::int64_t bin_capacity(const Scene& scene) {
  return FillLattice(scene).capacity();
}

double grid_cells_of_one_diameter(const Scene& scene) {
  const double d_max = scene.particles.diameter_m * (1 + scene.particles.diameter_spread);
  const HopperSpec& h = scene.hopper;
  // The solver's domain: the bin, the removal depth below the outlet and a diameter of margin.
  return std::ceil(h.bin_width_m / d_max) * std::ceil(h.thickness_m / d_max) *
         std::ceil((h.bin_height_m + scene.discharge.removal_depth_m + 2 * d_max) / d_max);
}

}  // namespace dem
