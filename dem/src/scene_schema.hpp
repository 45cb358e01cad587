// The scene schema's rows and the facts they are made of, shared by the parser
// (scene_parse.cpp), the cross-field rules (scene_rules.cpp) and the derived physics
// (scene_physics.cpp); the public face is dem/scene.hpp.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "dem/scene.hpp"

namespace dem::scene_schema {

// The fidelity presets' time-step fractions: of the Rayleigh time for Hertz-Mindlin, and a quarter
// of each of the contact time for a linear spring. The schema's prose, the validation, the run
// summaries and the tradeoff plan all read them from here.
struct FidelityPreset {
  Fidelity fidelity;
  const char* name;
  double hertz_time_step_fraction;
};
inline constexpr std::array<FidelityPreset, 3> kFidelityPresets{{
    {Fidelity::fast, "fast", 0.4},
    {Fidelity::balanced, "balanced", 0.2},
    {Fidelity::accurate, "accurate", 0.1},
}};
inline constexpr double kLinearShareOfHertzFraction = 0.25;

// The largest time-step fraction the selector accepts: 0.4 of the Rayleigh time (the fast preset's,
// Hertz-Mindlin), 0.2 of the contact time (linear; docs/physics.md, Time step).
inline constexpr double kMaxHertzTimeStepFraction = 0.4;
inline constexpr double kMaxLinearTimeStepFraction = 0.2;

const FidelityPreset& preset_of(Fidelity fidelity);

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
inline constexpr AlternativeKeys kSurfaceTensionOrBond{"liquid.surface_tension_n_m",
                                                       "liquid.bond_number"};
inline constexpr AlternativeKeys kContentOrVolumeRatio{"liquid.content", "liquid.volume_ratio"};
inline constexpr std::array kAlternativeKeys{kSurfaceTensionOrBond, kContentOrVolumeRatio};

// The other key of an alternative pair, or empty.
std::string alternative_of(const std::string& key);

// Bounds in messages are exact: whole numbers as integers, others as the shortest text that reads
// back as the same double.
std::string format_number(double value);

// The allowed values as messages and docs give them: "[0, 1]", "one of ...".
std::string range_text(const Field& field);

// The largest particle count accepted: memory per particle is about 1 KiB with its neighbour
// list, so this bounds one scene to a few GiB on the 24 GiB machines we run on.
inline constexpr double kMaxParticles = 2e6;
// The neighbour grid's cells are at least the largest diameter wide and indexed by 32-bit ints.
inline constexpr double kMaxGridCells = 2147483647.0;

// Every key, in the order the docs, the canonical text and the messages list them.
const std::vector<Field>& schema();

// Completes a wet scene's pairs of alternative keys from the one given, and warns where the
// liquid-bridge regression leaves its fitted range.
void resolve_liquid(Scene& s, const std::set<std::string>& given,
                    const std::set<std::string>& failed, std::vector<FieldError>& errors,
                    std::vector<FieldError>& warnings);
// The rules that involve more than one key.
void check_cross_field(const Scene& s, const std::set<std::string>& given,
                       const std::set<std::string>& failed, std::vector<FieldError>& errors);

}  // namespace dem::scene_schema
