// A hopper scene: every input of one simulation, validated, in SI units.
//
// Front ends (the YAML reader of the client, later the protobuf converter of the server) flatten
// their input into a RawScene: dotted keys ("hopper.outlet_width_m") mapped to scalar text. The
// one schema below (scene_schema()) names every key with its unit, range and default; parse_scene
// checks a RawScene against it once, reporting every problem at once, and returns a Scene that the
// solver trusts without further checks.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace dem {

enum class ContactModel { hertz_mindlin, linear_spring_dashpot, walton_braun };
enum class ThicknessBoundary { periodic, walls };
// A scene's choice of numerical settings where it sets none itself (docs/speed-accuracy.md):
// each preset is a time-step fraction measured on the reference scenes.
enum class Fidelity { fast, balanced, accurate };

struct ParticleSpec {
  std::int64_t count = 0;
  double diameter_m = 0;
  // Diameters are uniform in [d(1 - spread), d(1 + spread)]; 0 is mono-disperse.
  double diameter_spread = 0;
  double density_kg_m3 = 0;
};

// Properties of one kind of contact (particle-particle or particle-wall).
struct ContactSpec {
  double restitution = 0;       // coefficient of normal restitution, dimensionless
  double friction = 0;          // Coulomb sliding friction coefficient, dimensionless
  double rolling_friction = 0;  // constant-torque rolling resistance coefficient, dimensionless
};

struct MaterialSpec {
  ContactModel contact_model = ContactModel::hertz_mindlin;
  double youngs_modulus_pa = 0;  // Hertz-Mindlin; walls share the particles' elastic constants
  double poisson_ratio = 0;
  double normal_stiffness_n_m = 0;  // linear spring-dashpot; k_t = (2/7) k_n
  ContactSpec particle_particle;
  ContactSpec particle_wall;
};

// A vertical bin of width bin_width_m above two walls inclined at half_angle_deg from the
// vertical, converging to a slot of width outlet_width_m at z = 0 spanning the thickness.
struct HopperSpec {
  double bin_width_m = 0;
  double bin_height_m = 0;  // top of the side walls above the outlet plane z = 0
  double outlet_width_m = 0;
  double half_angle_deg = 0;  // 90 is a flat-bottomed bin
  double thickness_m = 0;
  ThicknessBoundary thickness_boundary = ThicknessBoundary::periodic;
};

struct FillSpec {
  // Settled when the mean kinetic energy per particle is below this fraction of m g d.
  double settle_kinetic_energy_ratio = 0;
  double max_settle_time_s = 0;
};

struct DischargeSpec {
  double removal_depth_m = 0;  // a particle whose centre is this far below z = 0 leaves
  double end_mass_fraction = 0;
  double max_time_s = 0;
  double jam_time_s = 0;           // no particle left for this long while some remain: jammed
  double steady_window_start = 0;  // fraction of the discharged mass where the rate fit starts
  double steady_window_end = 0;
};

struct NumericsSpec {
  // dt = time_step_fraction * reference time: the Rayleigh time (Hertz) or the contact time
  // pi sqrt(m*/k_n) (linear), docs/physics.md, Contact.
  double time_step_fraction = 0;
  double neighbor_skin_m = 0;
  std::int64_t health_check_interval_steps = 0;
  double max_overlap_fraction = 0;  // of the smaller diameter of the pair
};

// Pendular liquid bridges between touching surfaces (docs/physics.md, Wet cohesion). A scene gives
// the surface tension or the Bond number, and the liquid content as V/V_p or V/R^3; the others are
// derived by parse_scene. Absent (wet = false): a dry scene, which runs the dry kernel.
struct LiquidSpec {
  bool wet = false;
  double surface_tension_n_m = 0;  // gamma
  double bond_number = 0;          // Bo = 3 gamma / (2 R^2 rho g), eq. 8, nominal R
  double contact_angle_deg = 0;    // beta
  double content = 0;              // bridge volume over particle volume V/V_p (nominal particle)
  double volume_ratio = 0;         // V/R^3 = (4 pi / 3) V/V_p
  double viscosity_pa_s = 0;       // 0: no squeeze film
  double min_gap_m = 0;            // h_min of the squeeze film (asperity height)
  // The radius of curvature of the outlet's lips, m, for the bridge a lip holds
  // (laws/lip_bridge.hpp); 0 a sharp lip, which holds none; infinite (not given) a lip that
  // bridges as the wall's face does.
  double outlet_lip_radius_m = std::numeric_limits<double>::infinity();

  double bridge_volume_m3(double nominal_radius_m) const {
    return volume_ratio * nominal_radius_m * nominal_radius_m * nominal_radius_m;
  }
};

struct OutputSpec {
  double sample_interval_s = 0;  // M(t) samples and progress reports
  double vtk_interval_s = 0;     // 0: no particle frames
};

struct Scene {
  std::string name;
  Fidelity fidelity = Fidelity::balanced;
  std::int64_t seed = 1;
  double gravity_m_s2 = 0;  // magnitude; gravity points along -z
  ParticleSpec particles;
  MaterialSpec material;
  HopperSpec hopper;
  FillSpec fill;
  DischargeSpec discharge;
  NumericsSpec numerics;
  LiquidSpec liquid;
  OutputSpec output;
};

// Unvalidated input: dotted key -> scalar text, as any front end flattens it.
using RawScene = std::map<std::string, std::string>;

struct FieldError {
  std::string key;
  std::string message;  // names the value and the allowed range
};

// A refused value as an error message shows it: whole and in quotes when short, its start and its
// length when not, so that no input makes a message (or a log line) megabytes long.
std::string quoted_for_message(const std::string& text);
// The same without the quotes: keys and numbers.
std::string clipped_for_message(const std::string& text);

struct SceneParseResult {
  std::optional<Scene> scene;
  std::vector<FieldError> errors;    // empty exactly when scene is set
  std::vector<FieldError> warnings;  // valid, but outside a model's fitted range
};

// Checks every key (unknown, missing, unparsable, out of range) and every cross-field rule
// (outlet wider than a particle, bin capacity, time-step stability, periodic thickness) and
// reports all problems at once.
SceneParseResult parse_scene(const RawScene& raw);

// Every key of the resolved scene, defaults and derived values included, as "key=value" lines in
// schema order, numbers in their shortest exact form; liquid keys only when wet. The name is left
// out: two scenes that differ only in their label are the same physics. Equal texts mean equal
// runs, so the job store keys jobs and cached results by a hash of this text.
std::string canonical_scene_text(const Scene& scene);

// One row of the schema: what a key means, its unit, range and default, for docs and messages.
struct FieldDoc {
  std::string key;
  std::string unit;
  std::string range;
  std::string default_value;  // "required" when there is none
  std::string description;
  bool text = false;                 // free text (the name), not a number or a choice
  bool whole_number = false;         // an integer key, or a choice read as its position
  std::vector<std::string> choices;  // a choice key's spellings, in its enum's order
  // The key that gives the same quantity another way (a scene gives one of the two), or empty.
  std::string alternative;
  // Not given, the value comes from other keys (default_value says how), or stays 0 where the
  // scene's models do not use the key.
  bool derived = false;
};
std::vector<FieldDoc> scene_field_docs();

// The schema as a Markdown table (docs/scene.md is generated from it and checked by a test).
std::string scene_schema_markdown();

// Quantities derived from a validated scene that front ends report.
double particle_mass_kg(const Scene& scene);  // of a particle of the nominal diameter
// Time step of the scene, s (docs/physics.md, Contact).
double time_step_s(const Scene& scene);
// Surface gap at which a liquid bridge ruptures, (1 + beta/2) V^(1/3) (eq. 5), m; 0 when dry.
double bridge_rupture_distance_m(const Scene& scene);
// The squeeze film's time-step limit m*/c, c = 6 pi eta R*^2 / h_min, over particle-particle and
// particle-wall pairs of the smallest particles, s; infinite for a dry or inviscid scene. The
// explicit stability bound is 2 m*/c (docs/physics.md, Wet cohesion); above half of it the
// film's velocity update overshoots (flips the approach speed's sign each step) and the measured
// discharge depends on dt (docs/stability.md), so we refuse from m*/c.
double viscous_time_step_limit_s(const Scene& scene);
// The time-step fraction of a fidelity preset, of the Rayleigh time (Hertz) or of the contact time
// (linear): the presets' table is kFidelityPresets in scene_schema.hpp, the one place the numbers
// live.
double preset_time_step_fraction(Fidelity fidelity, ContactModel model);
const char* to_string(Fidelity fidelity);
// Where the scene's time-step fraction came from, for its run summary: "fidelity" when it is the
// preset's (the scene gave none, or the same value), else "scene".
const char* time_step_fraction_source(const Scene& scene);
// The largest time-step fraction the selector accepts for the scene's contact model.
double max_time_step_fraction(ContactModel model);
// How many particles the fill lattice can place in the bin.
std::int64_t bin_capacity(const Scene& scene);
// Cells of one largest diameter in the solver's domain (bin, removal depth, margin): an upper
// bound on the neighbour grid's cells, whose indices are 32-bit.
double grid_cells_of_one_diameter(const Scene& scene);

}  // namespace dem
