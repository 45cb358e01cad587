// The scene schema: one row per key, with its unit, range, default and prose (docs/scene.md is
// generated from it), and the fidelity presets.
#include "scene_schema.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "text/number_text.hpp"

namespace dem::scene_schema {

const FidelityPreset& preset_of(Fidelity fidelity) {
  for (const FidelityPreset& preset : kFidelityPresets) {
    if (preset.fidelity == fidelity) return preset;
  }
  return kFidelityPresets[1];
}

std::string alternative_of(const std::string& key) {
  for (const AlternativeKeys& pair : kAlternativeKeys) {
    if (key == pair.first) return pair.second;
    if (key == pair.second) return pair.first;
  }
  return "";
}

// Bounds in messages are exact: whole numbers as integers, others as the shortest text that reads
// back as the same double.
std::string format_number(double value) {
  if (value == std::floor(value) && std::abs(value) < 1e9) {
    return std::to_string(static_cast<std::int64_t>(value));
  }
  return text::shortest(value);
}

std::string range_text(const Field& field) {
  if (std::holds_alternative<TextAccess>(field.access)) {
    return "text of at most " + std::to_string(field.max_text_bytes) + " bytes";
  }
  if (!field.choices.empty()) {
    std::string text = "one of ";
    for (std::size_t i = 0; i < field.choices.size(); ++i) {
      text += (i ? ", " : "") + field.choices[i];
    }
    return text;
  }
  if (!field.lower && !field.upper) return "any";
  std::string text = field.lower
                         ? (field.lower->inclusive ? "[" : "(") + format_number(field.lower->value)
                         : std::string("(-inf");
  text += ", ";
  text += field.upper ? format_number(field.upper->value) + (field.upper->inclusive ? "]" : ")")
                      : std::string("inf)");
  return text;
}

namespace {

// The presets' fractions as the schema's prose gives them: "0.4, 0.2 or 0.1 (Hertz; 0.1, 0.05,
// 0.025 linear)".
std::string preset_fractions_text() {
  std::string hertz, linear;
  for (std::size_t k = 0; k < kFidelityPresets.size(); ++k) {
    const double fraction = kFidelityPresets[k].hertz_time_step_fraction;
    hertz += (k == 0                             ? ""
              : k + 1 == kFidelityPresets.size() ? " or "
                                                 : ", ") +
             format_number(fraction);
    linear += (k == 0 ? "" : ", ") + format_number(fraction * kLinearShareOfHertzFraction);
  }
  return hertz + " (Hertz; " + linear + " linear)";
}

Field real(std::string key, std::string unit, std::optional<Bound> lower,
           std::optional<Bound> upper, Presence presence, std::string default_text,
           RealAccess access, std::string description) {
  Field f;
  f.key = std::move(key);
  f.unit = std::move(unit);
  f.lower = lower;
  f.upper = upper;
  f.presence = presence;
  f.default_text = std::move(default_text);
  f.access = std::move(access);
  f.description = std::move(description);
  return f;
}

Field integer(std::string key, double lower, double upper, Presence presence,
              std::string default_text, IntegerAccess access, std::string description) {
  Field f = real(std::move(key), "1", Bound{lower, true}, Bound{upper, true}, presence,
                 std::move(default_text), nullptr, std::move(description));
  f.access = std::move(access);
  return f;
}

Field choice(std::string key, std::vector<std::string> choices, std::string default_text,
             EnumAccess access, std::string description) {
  Field f;
  f.key = std::move(key);
  f.unit = std::string(1, '-');
  f.choices = std::move(choices);
  f.presence = Presence::defaulted;
  f.default_text = std::move(default_text);
  f.access = std::move(access);
  f.description = std::move(description);
  return f;
}

constexpr Bound above(double v) {
  return {v, false};
}
constexpr Bound at_least(double v) {
  return {v, true};
}
constexpr Bound below(double v) {
  return {v, false};
}
constexpr Bound at_most(double v) {
  return {v, true};
}

std::vector<Field> contact_fields(const std::string& prefix, const std::string& label,
                                  ContactSpec MaterialSpec::*member, const std::string& e_default,
                                  const std::string& mu_default) {
  auto spec = [member](Scene& s) -> ContactSpec& { return s.material.*member; };
  return {
      real(
          prefix + "restitution", "1", above(0), at_most(1), Presence::defaulted, e_default,
          [spec](Scene& s) -> double& { return spec(s).restitution; },
          "Coefficient of normal restitution, " + label + "."),
      real(
          prefix + "friction", "1", at_least(0), at_most(10), Presence::defaulted, mu_default,
          [spec](Scene& s) -> double& { return spec(s).friction; },
          "Coulomb sliding friction coefficient, " + label + "."),
      real(
          prefix + "rolling_friction", "1", at_least(0), at_most(1), Presence::defaulted, "0",
          [spec](Scene& s) -> double& { return spec(s).rolling_friction; },
          "Constant-torque rolling resistance coefficient, " + label + "; 0 turns it off."),
  };
}

}  // namespace

const std::vector<Field>& schema() {
  static const std::vector<Field> fields = [] {
    std::vector<Field> f;
    Field name;
    name.key = "name";
    name.unit = std::string(1, '-');
    name.presence = Presence::defaulted;
    name.default_text = "\"\"";
    name.max_text_bytes = 200;
    name.access = TextAccess([](Scene& s) -> std::string& { return s.name; });
    name.description = "Free text naming the scene in reports.";
    f.push_back(name);
    f.push_back(choice(
        "fidelity",
        {to_string(Fidelity::fast), to_string(Fidelity::balanced), to_string(Fidelity::accurate)},
        to_string(Fidelity::balanced),
        {[](Scene& s, int v) { s.fidelity = Fidelity(v); },
         [](const Scene& s) { return int(s.fidelity); }},
        "Numerical settings the scene does not give itself: the time-step fraction " +
            preset_fractions_text() + ", chosen from measured trades (docs/speed-accuracy.md)."));
    f.push_back(integer(
        "seed", 0, 9.007199254740992e15, Presence::defaulted, "1",
        [](Scene& s) -> std::int64_t& { return s.seed; },
        "Seed of the deterministic fill; the same seed gives the same run."));
    f.push_back(real(
        "gravity_m_s2", "m/s^2", above(0), at_most(1000), Presence::defaulted, "9.81",
        [](Scene& s) -> double& { return s.gravity_m_s2; },
        "Magnitude of gravity, pointing along -z."));

    f.push_back(integer(
        "particles.count", 1, kMaxParticles, Presence::required, "",
        [](Scene& s) -> std::int64_t& { return s.particles.count; },
        "Number of particles filled into the bin."));
    f.push_back(real(
        "particles.diameter_m", "m", above(0), at_most(1), Presence::required, "",
        [](Scene& s) -> double& { return s.particles.diameter_m; },
        "Nominal particle diameter d."));
    f.push_back(real(
        "particles.diameter_spread", "1", at_least(0), at_most(0.5), Presence::defaulted, "0",
        [](Scene& s) -> double& { return s.particles.diameter_spread; },
        "Diameters are uniform in [d(1-s), d(1+s)]; 0 is mono-disperse."));
    f.push_back(real(
        "particles.density_kg_m3", "kg/m^3", above(0), at_most(1e5), Presence::required, "",
        [](Scene& s) -> double& { return s.particles.density_kg_m3; },
        "Particle material density rho."));

    f.push_back(choice("material.contact_model",
                       {"hertz_mindlin", "linear_spring_dashpot", "walton_braun"}, "hertz_mindlin",
                       {[](Scene& s, int v) { s.material.contact_model = ContactModel(v); },
                        [](const Scene& s) { return int(s.material.contact_model); }},
                       "Normal/tangential contact law (docs/physics.md, Contact)."));
    f.push_back(real(
        "material.youngs_modulus_pa", "Pa", at_least(1e4), at_most(1e12), Presence::derived,
        "required for hertz_mindlin",
        [](Scene& s) -> double& { return s.material.youngs_modulus_pa; },
        "Young's modulus E of particles and walls (Hertz-Mindlin)."));
    f.push_back(real(
        "material.poisson_ratio", "1", at_least(0), below(0.5), Presence::defaulted, "0.3",
        [](Scene& s) -> double& { return s.material.poisson_ratio; },
        "Poisson's ratio of particles and walls (Hertz-Mindlin)."));
    f.push_back(real(
        "material.normal_stiffness_n_m", "N/m", above(0), at_most(1e12), Presence::derived,
        "required for linear_spring_dashpot and walton_braun",
        [](Scene& s) -> double& { return s.material.normal_stiffness_n_m; },
        "Normal spring constant k_n (linear), or Walton-Braun's loading stiffness k1 (its "
        "unloading k2 = k1/e^2); k_t = (2/7) k_n."));
    for (auto& c : contact_fields("material.particle_particle.", "particle-particle",
                                  &MaterialSpec::particle_particle, "0.94", "0.2")) {
      f.push_back(std::move(c));
    }
    for (auto& c : contact_fields("material.particle_wall.", "particle-wall",
                                  &MaterialSpec::particle_wall, "0.9", "0.2")) {
      f.push_back(std::move(c));
    }

    f.push_back(real(
        "hopper.bin_width_m", "m", above(0), at_most(10), Presence::required, "",
        [](Scene& s) -> double& { return s.hopper.bin_width_m; },
        "Width W of the vertical bin (side walls at x = +-W/2)."));
    f.push_back(real(
        "hopper.bin_height_m", "m", above(0), at_most(100), Presence::required, "",
        [](Scene& s) -> double& { return s.hopper.bin_height_m; },
        "Height of the top of the side walls above the outlet plane z = 0."));
    f.push_back(real(
        "hopper.outlet_width_m", "m", above(0), at_most(10), Presence::required, "",
        [](Scene& s) -> double& { return s.hopper.outlet_width_m; },
        "Width W_o of the slot outlet at z = 0; must exceed the largest diameter."));
    f.push_back(real(
        "hopper.half_angle_deg", "deg", above(0), at_most(90), Presence::required, "",
        [](Scene& s) -> double& { return s.hopper.half_angle_deg; },
        "Half-angle theta of the inclined walls from the vertical; 90 is flat."));
    f.push_back(real(
        "hopper.thickness_m", "m", above(0), at_most(10), Presence::required, "",
        [](Scene& s) -> double& { return s.hopper.thickness_m; },
        "Thickness T of the quasi-3-D hopper along y."));
    f.push_back(choice("hopper.thickness_boundary", {"periodic", "walls"}, "periodic",
                       {[](Scene& s, int v) { s.hopper.thickness_boundary = ThicknessBoundary(v); },
                        [](const Scene& s) { return int(s.hopper.thickness_boundary); }},
                       "Periodic along y, or frictional front/back walls at y = 0 and y = T."));

    f.push_back(real(
        "fill.settle_kinetic_energy_ratio", "1", above(0), at_most(1), Presence::defaulted, "1e-4",
        [](Scene& s) -> double& { return s.fill.settle_kinetic_energy_ratio; },
        "Fill ends when the mean kinetic energy per particle is below this times m g d."));
    f.push_back(real(
        "fill.max_settle_time_s", "s", above(0), at_most(1e4), Presence::defaulted, "2",
        [](Scene& s) -> double& { return s.fill.max_settle_time_s; },
        "Fill ends after this simulated time even if not settled."));

    f.push_back(real(
        "discharge.removal_depth_m", "m", above(0), at_most(100), Presence::derived, "2 d",
        [](Scene& s) -> double& { return s.discharge.removal_depth_m; },
        "A particle whose centre falls this far below z = 0 is counted and removed."));
    f.push_back(real(
        "discharge.end_mass_fraction", "1", above(0), at_most(1), Presence::defaulted, "1",
        [](Scene& s) -> double& { return s.discharge.end_mass_fraction; },
        "Discharge ends when this fraction of the filled mass has left."));
    f.push_back(real(
        "discharge.max_time_s", "s", above(0), at_most(1e5), Presence::defaulted, "30",
        [](Scene& s) -> double& { return s.discharge.max_time_s; },
        "Discharge ends after this simulated time."));
    f.push_back(real(
        "discharge.jam_time_s", "s", above(0), at_most(1e5), Presence::defaulted, "1",
        [](Scene& s) -> double& { return s.discharge.jam_time_s; },
        "No particle leaving for this long while some remain is a jam."));
    f.push_back(real(
        "discharge.steady_window_start", "1", at_least(0), below(1), Presence::defaulted, "0.2",
        [](Scene& s) -> double& { return s.discharge.steady_window_start; },
        "Start of the rate fit, as a fraction of the discharged mass."));
    f.push_back(real(
        "discharge.steady_window_end", "1", above(0), at_most(1), Presence::defaulted, "0.8",
        [](Scene& s) -> double& { return s.discharge.steady_window_end; },
        "End of the rate fit, as a fraction of the discharged mass."));

    f.push_back(real(
        "numerics.time_step_fraction", "1", above(0), std::nullopt, Presence::derived,
        "from fidelity: " +
            format_number(
                preset_time_step_fraction(Fidelity::balanced, ContactModel::hertz_mindlin)) +
            " (hertz_mindlin), " +
            format_number(preset_time_step_fraction(Fidelity::balanced,
                                                    ContactModel::linear_spring_dashpot)) +
            " (linear, walton_braun) when balanced",
        [](Scene& s) -> double& { return s.numerics.time_step_fraction; },
        "Time step as a fraction of the Rayleigh time (Hertz) or of the contact time pi "
        "sqrt(m*/k_n) (linear; for walton_braun with its stiffest, unloading k2 = k1/e^2 of the "
        "smaller restitution); at most " +
            format_number(kMaxHertzTimeStepFraction) + " (Hertz) or " +
            format_number(kMaxLinearTimeStepFraction) + " (linear, walton_braun)."));
    f.push_back(real(
        "numerics.neighbor_skin_m", "m", above(0), at_most(10), Presence::derived, "0.2 d",
        [](Scene& s) -> double& { return s.numerics.neighbor_skin_m; },
        "Verlet-list skin; lists are rebuilt when a particle moved half of it."));
    f.push_back(integer(
        "numerics.health_check_interval_steps", 1, 1e9, Presence::defaulted, "200",
        [](Scene& s) -> std::int64_t& { return s.numerics.health_check_interval_steps; },
        "Steps between checks for NaN, overlap, escape and energy growth."));
    f.push_back(real(
        "numerics.max_overlap_fraction", "1", above(0), at_most(1), Presence::defaulted, "0.05",
        [](Scene& s) -> double& { return s.numerics.max_overlap_fraction; },
        "An overlap above this fraction of the smaller diameter is divergence."));

    f.push_back(real(
        "liquid.surface_tension_n_m", "N/m", above(0), at_most(10), Presence::derived,
        "give it or liquid.bond_number",
        [](Scene& s) -> double& { return s.liquid.surface_tension_n_m; },
        "Surface tension gamma of the bridging liquid; any liquid.* key makes the "
        "scene wet."));
    f.push_back(real(
        "liquid.bond_number", "1", above(0), at_most(1e5), Presence::derived,
        "give it or liquid.surface_tension_n_m",
        [](Scene& s) -> double& { return s.liquid.bond_number; },
        "Bond number Bo = 3 gamma / (2 R^2 rho g) (eq. 8) at the nominal radius; "
        "gamma is derived from it."));
    f.push_back(real(
        "liquid.contact_angle_deg", "deg", at_least(0), below(90), Presence::defaulted, "0",
        [](Scene& s) -> double& { return s.liquid.contact_angle_deg; },
        "Contact angle beta of the liquid on the solid; above 40 a warning (outside "
        "the regression's small-angle fit)."));
    f.push_back(real(
        "liquid.content", "1", above(0), at_most(0.5), Presence::derived,
        "give it or liquid.volume_ratio", [](Scene& s) -> double& { return s.liquid.content; },
        "Volume of each bridge over the nominal particle volume, V/V_p; above 0.05 (the "
        "study's range) a warning."));
    f.push_back(real(
        "liquid.volume_ratio", "1", above(0), at_most(2), Presence::derived,
        "give it or liquid.content", [](Scene& s) -> double& { return s.liquid.volume_ratio; },
        "Volume of each bridge over the nominal radius cubed, V/R^3 = (4 pi/3) V/V_p."));
    f.push_back(real(
        "liquid.viscosity_pa_s", "Pa s", at_least(0), at_most(1e3), Presence::derived,
        "required when wet", [](Scene& s) -> double& { return s.liquid.viscosity_pa_s; },
        "Viscosity eta of the squeeze film (eq. 6); 0 turns the film off."));
    f.push_back(real(
        "liquid.min_gap_m", "m", above(0), at_most(1), Presence::derived, "d/100",
        [](Scene& s) -> double& { return s.liquid.min_gap_m; },
        "Asperity height h_min flooring the squeeze film's gap."));
    f.push_back(real(
        "liquid.outlet_lip_radius_m", "m", at_least(0), at_most(1), Presence::derived,
        "a face's bridge", [](Scene& s) -> double& { return s.liquid.outlet_lip_radius_m; },
        "Radius of curvature rho of the outlet's lips: a lip's bridge is the wall's times "
        "sqrt(rho/(R+rho)) (Derjaguin); 0 is a sharp lip, which holds none."));

    f.push_back(real(
        "output.sample_interval_s", "s", above(0), at_most(100), Presence::defaulted, "0.01",
        [](Scene& s) -> double& { return s.output.sample_interval_s; },
        "Interval of the M(t) samples and progress reports (simulated time)."));
    f.push_back(real(
        "output.vtk_interval_s", "s", at_least(0), at_most(100), Presence::defaulted, "0",
        [](Scene& s) -> double& { return s.output.vtk_interval_s; },
        "Interval of the ParaView frames (simulated time; each taken at the first health check "
        "at or after it is due, docs/paraview.md); 0 writes none."));
    return f;
  }();
  return fields;
}

}  // namespace dem::scene_schema
