// Parsing a scene: every key checked against the schema (scene_schema.cpp), defaults applied,
// the cross-field rules run (scene_rules.cpp), all problems reported at once; and the schema as
// text (canonical scene text, docs).
#include <charconv>
#include <cmath>
#include <set>

#include "dem/scene.hpp"
#include "scene_schema.hpp"
#include "text/closest_name.hpp"
#include "text/number_text.hpp"

namespace dem {

namespace {
constexpr std::size_t kShownBytes = 64;
}  // namespace

std::string clipped_for_message(const std::string& text) {
  if (text.size() <= kShownBytes) return text;
  return text.substr(0, kShownBytes) + "... (" + std::to_string(text.size()) + " bytes)";
}

std::string quoted_for_message(const std::string& text) {
  // Appended piece by piece: GCC 12 takes the chain of operator+ for an overlapping copy.
  std::string quoted = "'";
  if (text.size() <= kShownBytes) return quoted.append(text).append("'");
  return quoted.append(text, 0, kShownBytes)
      .append("...' (")
      .append(std::to_string(text.size()))
      .append(" bytes)");
}

namespace {

using namespace scene_schema;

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
      value = text::shortest((*access)(copy));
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

}  // namespace dem
