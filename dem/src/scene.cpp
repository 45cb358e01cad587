#include "dem/scene.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include "dem/laws/liquid_bridge.hpp"
#include "dem/laws/squeeze_film.hpp"
#include "fill.hpp"
#include "hopper_geometry.hpp"
#include "text/closest_name.hpp"
#include "text/number_text.hpp"
#include "time_step.hpp"

namespace dem {

namespace {
constexpr std::size_t kShownBytes = 64;

// The fidelity presets' time-step fractions: of the Rayleigh time for Hertz-Mindlin, and a quarter
// of each of the contact time for a linear spring. The schema's prose, the validation, the run
// summaries and the tradeoff plan all read them from here.
struct FidelityPreset {
  Fidelity fidelity;
  const char* name;
  double hertz_time_step_fraction;
};
constexpr std::array<FidelityPreset, 3> kFidelityPresets{{
    {Fidelity::fast, "fast", 0.4},
    {Fidelity::balanced, "balanced", 0.2},
    {Fidelity::accurate, "accurate", 0.1},
}};
constexpr double kLinearShareOfHertzFraction = 0.25;

// The largest time-step fraction the selector accepts: 0.4 of the Rayleigh time (the fast preset's,
// Hertz-Mindlin), 0.2 of the contact time (linear; docs/physics.md, Time step).
constexpr double kMaxHertzTimeStepFraction = 0.4;
constexpr double kMaxLinearTimeStepFraction = 0.2;

const FidelityPreset& preset_of(Fidelity fidelity) {
  for (const FidelityPreset& preset : kFidelityPresets) {
    if (preset.fidelity == fidelity) return preset;
  }
  return kFidelityPresets[1];
}
}  // namespace

std::string clipped_for_message(const std::string& text) {
  if (text.size() <= kShownBytes) return text;
  return text.substr(0, kShownBytes) + "... (" + std::to_string(text.size()) + " bytes)";
}

std::string quoted_for_message(const std::string& text) {
  if (text.size() <= kShownBytes) return "'" + text + "'";
  return "'" + text.substr(0, kShownBytes) + "...' (" + std::to_string(text.size()) + " bytes)";
}
namespace {

// How a key's default is found when the key is absent.
enum class Presence { required, defaulted, derived };

using RealAccess = std::function<double&(Scene&)>;
using IntegerAccess = std::function<std::int64_t&(Scene&)>;
// An enum key reads and writes the enumerator's position in the field's choices.
struct EnumAccess {
  std::function<void(Scene&, int)> set;
  std::function<int(const Scene&)> get;
};
using TextAccess = std::function<std::string&(Scene&)>;

struct Bound {
  double value;
  bool inclusive;
};

struct Field {
  std::string key;
  std::string unit;
  std::string description;
  Presence presence = Presence::required;
  std::string default_text;  // the default as it would be written, or how it is derived
  std::optional<Bound> lower;
  std::optional<Bound> upper;
  std::vector<std::string> choices;  // enum spellings, in the enum's order
  std::size_t max_text_bytes = 0;    // the longest free text a text key takes
  std::variant<RealAccess, IntegerAccess, EnumAccess, TextAccess> access;
};

// Two keys that give one quantity two ways: a wet scene gives one of them, never both.
struct AlternativeKeys {
  const char* first;
  const char* second;
};
constexpr AlternativeKeys kSurfaceTensionOrBond{"liquid.surface_tension_n_m", "liquid.bond_number"};
constexpr AlternativeKeys kContentOrVolumeRatio{"liquid.content", "liquid.volume_ratio"};
constexpr std::array kAlternativeKeys{kSurfaceTensionOrBond, kContentOrVolumeRatio};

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

// The largest particle count accepted: memory per particle is about 1 KiB with its neighbour
// list, so this bounds one scene to a few GiB on the 24 GiB machines we run on.
constexpr double kMaxParticles = 2e6;
// The neighbour grid's cells are at least the largest diameter wide and indexed by 32-bit ints.
constexpr double kMaxGridCells = 2147483647.0;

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

std::optional<double> parse_real(const std::string& text) {
  double value = 0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec != std::errc() || ptr != last || !std::isfinite(value)) return std::nullopt;
  return value;
}

bool in_range(const Field& field, double value) {
  if (field.lower &&
      (field.lower->inclusive ? value < field.lower->value : value <= field.lower->value)) {
    return false;
  }
  if (field.upper &&
      (field.upper->inclusive ? value > field.upper->value : value >= field.upper->value)) {
    return false;
  }
  return true;
}

// Reads one key into the scene; returns an error message or nothing.
std::optional<std::string> assign(const Field& field, const std::string& text, Scene& scene) {
  if (auto* access = std::get_if<TextAccess>(&field.access)) {
    if (text.size() > field.max_text_bytes) {
      return std::to_string(text.size()) + " bytes; allowed " + range_text(field);
    }
    (*access)(scene) = text;
    return std::nullopt;
  }
  if (auto* access = std::get_if<EnumAccess>(&field.access)) {
    for (std::size_t i = 0; i < field.choices.size(); ++i) {
      if (field.choices[i] == text) {
        access->set(scene, static_cast<int>(i));
        return std::nullopt;
      }
    }
    return quoted_for_message(text) + " is not " + range_text(field);
  }
  const std::string unit = field.unit == "1" || field.unit == "-" ? "" : " " + field.unit;
  const std::string allowed = "allowed range " + range_text(field) + unit;
  if (auto* access = std::get_if<IntegerAccess>(&field.access)) {
    // Read whole numbers exactly: through a double, 2^53 + 1 would pass as 2^53.
    std::int64_t whole = 0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), whole);
    if (ec != std::errc() || ptr != text.data() + text.size()) {
      const auto value = parse_real(text);
      if (!value) return quoted_for_message(text) + " is not a finite number; " + allowed;
      if (*value != std::floor(*value))
        return clipped_for_message(text) + " is not a whole number; " + allowed;
      if (std::abs(*value) > 9.007199254740992e15) {
        return clipped_for_message(text) + " is outside the " + allowed;
      }
      whole = static_cast<std::int64_t>(*value);
    }
    if (whole < static_cast<std::int64_t>(field.lower->value) ||
        whole > static_cast<std::int64_t>(field.upper->value)) {
      return clipped_for_message(text) + " is outside the " + allowed;
    }
    (*access)(scene) = whole;
    return std::nullopt;
  }
  const auto value = parse_real(text);
  if (!value) return quoted_for_message(text) + " is not a finite number; " + allowed;
  if (!in_range(field, *value)) return clipped_for_message(text) + " is outside the " + allowed;
  std::get<RealAccess>(field.access)(scene) = *value;
  return std::nullopt;
}

void apply_default(const Field& field, Scene& scene) {
  if (field.presence != Presence::defaulted) return;
  if (!field.choices.empty()) {
    assign(field, field.default_text, scene);
  } else if (std::holds_alternative<TextAccess>(field.access)) {
    std::get<TextAccess>(field.access)(scene).clear();
  } else {
    assign(field, field.default_text, scene);
  }
}

// Rules that involve more than one key. Keys named in the messages are the ones to change.
// A wet scene (any liquid.* key given) needs gamma or Bo, V/V_p or V/R^3, and the viscosity;
// each pair is completed from the one given, at the nominal radius.
void resolve_liquid(Scene& s, const std::set<std::string>& given,
                    const std::set<std::string>& failed, std::vector<FieldError>& errors,
                    std::vector<FieldError>& warnings) {
  LiquidSpec& liquid = s.liquid;
  liquid.wet = false;
  for (const std::string& key : given) {
    if (key.rfind("liquid.", 0) == 0) liquid.wet = true;
  }
  if (!liquid.wet) return;
  auto one_of = [&](const AlternativeKeys& keys) {
    const char* first = keys.first;
    const char* second = keys.second;
    const bool has_first = given.count(first) > 0, has_second = given.count(second) > 0;
    if (has_first && has_second) {
      errors.push_back({second, std::string("give ") + first + " or " + second + ", not both"});
    } else if (!has_first && !has_second) {
      errors.push_back(
          {first, std::string("missing: a wet scene needs ") + first + " or " + second});
    }
    return has_first;
  };
  const double r = 0.5 * s.particles.diameter_m;
  // gamma = Bo * (2 R^2 rho g / 3), eq. 8.
  const double gamma_per_bond = 2 * r * r * s.particles.density_kg_m3 * s.gravity_m_s2 / 3;
  if (one_of(kSurfaceTensionOrBond)) {
    liquid.bond_number = liquid.surface_tension_n_m / gamma_per_bond;
  } else {
    liquid.surface_tension_n_m = liquid.bond_number * gamma_per_bond;
  }
  constexpr double kVolumeRatioPerContent = 4 * std::numbers::pi / 3;
  if (one_of(kContentOrVolumeRatio)) {
    liquid.volume_ratio = kVolumeRatioPerContent * liquid.content;
  } else {
    liquid.content = liquid.volume_ratio / kVolumeRatioPerContent;
  }
  if (!given.count("liquid.viscosity_pa_s")) {
    errors.push_back({"liquid.viscosity_pa_s",
                      "missing: required when wet (range [0, 1000] Pa s; 0 turns the squeeze film "
                      "off)"});
  }
  if (!given.count("liquid.min_gap_m")) liquid.min_gap_m = 0.01 * s.particles.diameter_m;
  if (!failed.count("liquid.contact_angle_deg") && liquid.contact_angle_deg > 40) {
    warnings.push_back({"liquid.contact_angle_deg",
                        format_number(liquid.contact_angle_deg) +
                            " deg is outside the small contact angles the Mikami regression was "
                            "fitted for (we warn above 40 deg): the bridge force does not follow "
                            "cos beta there"});
  }
  if (liquid.content > 0.05) {
    warnings.push_back(
        {"liquid.content", "V/V_p = " + text::significant(liquid.content, 4) +
                               " is above the study's 0.05: bridges of neighbours would merge and "
                               "the pendular model may not hold"});
  }
}

// A rule runs only when every key it reads is valid on its own: on a value that failed its own
// check it would only repeat that error.
void check_cross_field(const Scene& s, const std::set<std::string>& given,
                       const std::set<std::string>& failed, std::vector<FieldError>& errors) {
  const double d_max = s.particles.diameter_m * (1 + s.particles.diameter_spread);
  const auto& h = s.hopper;
  auto add = [&errors](std::string key, std::string message) {
    errors.push_back({std::move(key), std::move(message)});
  };
  auto valid = [&failed](std::initializer_list<const char*> keys) {
    for (const char* key : keys) {
      if (failed.count(key)) return false;
    }
    return true;
  };
  const bool diameter_valid = valid({"particles.diameter_m", "particles.diameter_spread"});
  if (s.material.contact_model == ContactModel::hertz_mindlin &&
      !given.count("material.youngs_modulus_pa")) {
    add("material.youngs_modulus_pa",
        "missing: required when material.contact_model is "
        "hertz_mindlin (range [10000, 1e+12] Pa)");
  }
  if (s.material.contact_model != ContactModel::hertz_mindlin &&
      !given.count("material.normal_stiffness_n_m")) {
    add("material.normal_stiffness_n_m",
        std::string("missing: required when material.contact_model is ") +
            (s.material.contact_model == ContactModel::walton_braun ? "walton_braun"
                                                                    : "linear_spring_dashpot") +
            " (range (0, 1e+12] N/m)");
  }
  if (diameter_valid && valid({"hopper.outlet_width_m"}) && h.outlet_width_m <= d_max) {
    add("hopper.outlet_width_m", format_number(h.outlet_width_m) +
                                     " m is not wider than the largest particle diameter " +
                                     text::significant(d_max, 4) + " m");
  }
  if (valid({"hopper.outlet_width_m", "hopper.bin_width_m"}) && h.outlet_width_m >= h.bin_width_m) {
    add("hopper.outlet_width_m",
        format_number(h.outlet_width_m) +
            " m must be narrower than hopper.bin_width_m = " + format_number(h.bin_width_m) + " m");
  }
  if (diameter_valid && valid({"hopper.bin_width_m"}) && h.bin_width_m < 3 * d_max) {
    add("hopper.bin_width_m", format_number(h.bin_width_m) +
                                  " m is narrower than three particle diameters (" +
                                  text::significant(3 * d_max, 4) + " m)");
  }
  const bool thickness_valid =
      diameter_valid && valid({"hopper.thickness_m", "hopper.thickness_boundary"});
  // Neighbours' images are all seen; a particle's own image must stay out of its reach.
  const double reach = d_max + bridge_rupture_distance_m(s);
  if (thickness_valid && h.thickness_boundary == ThicknessBoundary::periodic &&
      h.thickness_m <= reach) {
    add("hopper.thickness_m",
        format_number(h.thickness_m) + " m is not above the interaction range d_max + bridge " +
            "rupture distance = " + text::significant(reach, 4) +
            " m: a particle would touch its own periodic image; use thickness_boundary: walls or "
            "a larger thickness");
  }
  if (thickness_valid && h.thickness_boundary == ThicknessBoundary::walls &&
      h.thickness_m <= d_max) {
    add("hopper.thickness_m", format_number(h.thickness_m) +
                                  " m is not wider than the largest particle diameter " +
                                  text::significant(d_max, 4) + " m");
  }
  if (valid({"discharge.steady_window_start", "discharge.steady_window_end"}) &&
      s.discharge.steady_window_start >= s.discharge.steady_window_end) {
    add("discharge.steady_window_start", format_number(s.discharge.steady_window_start) +
                                             " must be below discharge.steady_window_end = " +
                                             format_number(s.discharge.steady_window_end));
  }
  const double max_fraction = max_time_step_fraction(s.material.contact_model);
  const bool stiffness_given = s.material.contact_model == ContactModel::hertz_mindlin
                                   ? given.count("material.youngs_modulus_pa") > 0
                                   : given.count("material.normal_stiffness_n_m") > 0;
  if (failed.empty() && stiffness_given && s.numerics.time_step_fraction > max_fraction) {
    add("numerics.time_step_fraction",
        format_number(s.numerics.time_step_fraction) + " gives dt = " +
            text::significant(time_step_s(s), 4) + " s, above the stability limit " +
            text::significant(max_fraction * reference_time_s(s), 4) + " s (fraction at most " +
            format_number(max_fraction) + " of the " +
            (s.material.contact_model == ContactModel::hertz_mindlin ? "Rayleigh" : "contact") +
            " time " + text::significant(reference_time_s(s), 4) + " s)");
  }
  const double viscous_limit = viscous_time_step_limit_s(s);
  if (failed.empty() && stiffness_given && s.liquid.wet && time_step_s(s) >= viscous_limit) {
    add("numerics.time_step_fraction",
        format_number(s.numerics.time_step_fraction) +
            " gives dt = " + text::significant(time_step_s(s), 4) +
            " s, not below the squeeze-film limit m*/c = " + text::significant(viscous_limit, 4) +
            " s (c = 6 pi eta R*^2 / h_min with liquid.viscosity_pa_s = " +
            format_number(s.liquid.viscosity_pa_s) +
            " and liquid.min_gap_m = " + text::significant(s.liquid.min_gap_m, 4) +
            "); use a fraction below " + text::significant(viscous_limit / reference_time_s(s), 4) +
            ", a larger min_gap_m or a smaller viscosity");
  }
  const double incline_height_m = HopperGeometry::transition_height_m(h);
  if (errors.empty() && incline_height_m >= h.bin_height_m) {
    add("hopper.half_angle_deg",
        format_number(h.half_angle_deg) + " deg gives inclined walls " +
            text::significant(incline_height_m, 4) + " m high, not below hopper.bin_height_m = " +
            format_number(h.bin_height_m) + " m (raise the bin or the angle)");
  }
  const double grid_cells = grid_cells_of_one_diameter(s);
  if (errors.empty() && grid_cells > kMaxGridCells) {
    add("particles.diameter_m",
        format_number(s.particles.diameter_m) +
            " m is too small for this hopper: its domain spans " +
            text::significant(grid_cells, 4) +
            " cells of the largest diameter, and the neighbour grid indexes at most " +
            text::significant(kMaxGridCells, 4) + " (a bin of at most that many particle volumes)");
  }
  if (errors.empty()) {
    const std::int64_t capacity = bin_capacity(s);
    if (s.particles.count > capacity) {
      add("particles.count", std::to_string(s.particles.count) +
                                 " particles do not fit in the bin: the fill places at most " +
                                 std::to_string(capacity) +
                                 " (raise hopper.bin_height_m or lower particles.count)");
    }
  }
}

}  // namespace

SceneParseResult parse_scene(const RawScene& raw) {
  SceneParseResult result;
  Scene scene;
  std::set<std::string> given;
  std::set<std::string> known;
  for (const Field& field : schema()) {
    known.insert(field.key);
    apply_default(field, scene);
  }
  for (const auto& [key, text] : raw) {
    if (!known.count(key)) {
      result.errors.push_back(
          {clipped_for_message(key),
           "unknown key" + text::did_you_mean(key, {known.begin(), known.end()})});
    }
  }
  for (const Field& field : schema()) {
    auto it = raw.find(field.key);
    if (it == raw.end()) {
      if (field.presence == Presence::required) {
        result.errors.push_back(
            {field.key, "missing: required (" + range_text(field) +
                            (field.unit == "1" || field.unit == "-" ? "" : " " + field.unit) +
                            ")"});
      }
      continue;
    }
    given.insert(field.key);
    if (auto message = assign(field, it->second, scene)) {
      result.errors.push_back({field.key, *message});
    }
  }
  std::set<std::string> failed;
  for (const FieldError& error : result.errors) failed.insert(error.key);

  const double d = scene.particles.diameter_m;
  if (!given.count("discharge.removal_depth_m")) scene.discharge.removal_depth_m = 2 * d;
  if (!given.count("numerics.neighbor_skin_m")) scene.numerics.neighbor_skin_m = 0.2 * d;
  if (!given.count("numerics.time_step_fraction")) {
    scene.numerics.time_step_fraction =
        preset_time_step_fraction(scene.fidelity, scene.material.contact_model);
  }
  resolve_liquid(scene, given, failed, result.errors, result.warnings);
  check_cross_field(scene, given, failed, result.errors);
  if (result.errors.empty()) result.scene = scene;
  return result;
}

std::string canonical_scene_text(const Scene& scene) {
  Scene copy = scene;  // the accessors hand out references into a mutable scene
  std::string text;
  for (const Field& field : schema()) {
    // The preset's whole effect is in the numerics it resolved to, so a scene that names a
    // preset and one that gives the same settings are one scene, with one result.
    if (field.key == "name" || field.key == "fidelity") continue;
    if (field.key.rfind("liquid.", 0) == 0 && !scene.liquid.wet) continue;
    // Not given, the lip bridges as a face: the scene as it was before the key, with its hash.
    if (field.key == "liquid.outlet_lip_radius_m" && std::isinf(scene.liquid.outlet_lip_radius_m)) {
      continue;
    }
    std::string value;
    if (const auto* access = std::get_if<EnumAccess>(&field.access)) {
      value = field.choices.at(static_cast<std::size_t>(access->get(scene)));
    } else if (const auto* access = std::get_if<IntegerAccess>(&field.access)) {
      value = std::to_string((*access)(copy));
    } else if (const auto* access = std::get_if<RealAccess>(&field.access)) {
      char buffer[32];
      const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, (*access)(copy));
      value.assign(buffer, end);
    } else {
      value = std::get<TextAccess>(field.access)(copy);
    }
    text += field.key;
    text += '=';
    text += value;
    text += '\n';
  }
  return text;
}

std::vector<FieldDoc> scene_field_docs() {
  std::vector<FieldDoc> docs;
  for (const Field& field : schema()) {
    docs.push_back({field.key, field.unit, range_text(field),
                    field.presence == Presence::required ? "required" : field.default_text,
                    field.description, std::holds_alternative<TextAccess>(field.access),
                    std::holds_alternative<IntegerAccess>(field.access) ||
                        std::holds_alternative<EnumAccess>(field.access),
                    field.choices, alternative_of(field.key), field.presence == Presence::derived});
  }
  return docs;
}

std::string scene_schema_markdown() {
  std::string md = "| key | unit | range | default | meaning |\n|---|---|---|---|---|\n";
  for (const FieldDoc& doc : scene_field_docs()) {
    md += "| `" + doc.key + "` | " + doc.unit + " | " + doc.range + " | " + doc.default_value +
          " | " + doc.description + " |\n";
  }
  return md;
}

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
