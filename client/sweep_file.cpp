#include "sweep_file.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <map>
#include <set>
#include <vector>

#include "scene_file.hpp"
#include "text/closest_name.hpp"
#include "wire/scene_codec.hpp"

namespace hopper {
namespace {

std::string at(const std::string& source, const YAML::Node& node) {
  return source + ":" + std::to_string(node.Mark().line + 1) + ": ";
}

// `seeds: {until_relative_ci: F, min: N, max: N}` (docs/sweeps.md): replicates by precision. The
// defaults and the ranges are the expansion's, on both sides of the wire.
void read_replicates(const YAML::Node& node, const std::string& source,
                     hopper::v1::Replicates& replicates, std::vector<std::string>& errors) {
  bool target = false;
  for (const auto& entry : node) {
    const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : std::string("?");
    const std::string text = entry.second.IsScalar() ? entry.second.Scalar() : std::string("?");
    const std::string where = at(source, entry.second) + "seeds." + key + ": '" + text + "' ";
    try {
      if (key == "until_relative_ci") {
        target = true;
        replicates.set_until_relative_ci95(entry.second.as<double>());
      } else if (key == "min") {
        replicates.set_min_seeds(entry.second.as<int>());
      } else if (key == "max") {
        replicates.set_max_seeds(entry.second.as<int>());
      } else {
        errors.push_back(at(source, entry.first) + "seeds." + key + ": unknown key" +
                         text::did_you_mean(key, {"until_relative_ci", "min", "max"}) +
                         " (until_relative_ci, min, max)");
      }
    } catch (const YAML::Exception&) {
      errors.push_back(where + (key == "until_relative_ci" ? "is not a number"
                                                           : "is not a whole number of seeds"));
    }
  }
  if (!target) {
    errors.push_back(at(source, node) +
                     "seeds.until_relative_ci: missing (the target half-width of each point's 95% "
                     "interval, as a fraction of its mean rate: 0.02 is 2%)");
  }
}

// The wire's name of a sweep field as the file spells it.
std::string file_key(const std::string& wire_key) {
  static const std::map<std::string, std::string> names = {
      {"replicates", "seeds"},
      {"replicates.until_relative_ci95", "seeds.until_relative_ci"},
      {"replicates.min_seeds", "seeds.min"},
      {"replicates.max_seeds", "seeds.max"}};
  const auto name = names.find(wire_key);
  return name == names.end() ? wire_key : name->second;
}

}  // namespace

SweepFileResult read_sweep_file(const std::filesystem::path& path,
                                const wire::SweepLimits& limits) {
  const auto text = read_text_file(path);
  if (!text) {
    SweepFileResult result;
    result.errors.push_back(path.string() + ": " + unreadable_reason(path));
    return result;
  }
  return read_sweep_text(*text, path.string(), path.parent_path(), limits);
}

SweepFileResult read_sweep_text(const std::string& text, const std::string& source,
                                const std::filesystem::path& base_directory,
                                const wire::SweepLimits& limits) {
  SweepFileResult result;
  if (const auto problem = not_yaml_text(text)) {
    result.errors.push_back(source + ": " + *problem + "; a sweep file is YAML text");
    return result;
  }
  hopper::v1::SweepSpec spec;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    result.errors.push_back(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
    return result;
  }
  if (!root.IsMap()) {
    result.errors.push_back(source +
                            ": a sweep file is a YAML mapping (name, scene, combination, axes)");
    return result;
  }
  std::set<std::string> seen;
  std::filesystem::path scene_path;
  // The line of each top-level key and of each axis, for the errors found after reading: the
  // expansion names an axis by its place ("axes[1].values"), the file by its line.
  std::map<std::string, int> key_lines;
  std::vector<int> axis_lines;
  for (const auto& entry : root) {
    if (!entry.first.IsScalar()) {
      result.errors.push_back(at(source, entry.first) + "a key must be a plain name");
      continue;
    }
    const std::string key = entry.first.Scalar();
    const YAML::Node& value = entry.second;
    key_lines.emplace(key, entry.first.Mark().line + 1);
    if (!seen.insert(key).second) {
      result.errors.push_back(at(source, entry.first) + key + ": given twice");
      continue;
    }
    if (key == "name" && value.IsScalar()) {
      spec.set_name(value.Scalar());
    } else if (key == "scene" && value.IsScalar()) {
      scene_path = base_directory / value.Scalar();
    } else if (key == "combination" && value.IsScalar()) {
      if (value.Scalar() == "grid") {
        spec.set_combination(hopper::v1::GRID);
      } else if (value.Scalar() == "list") {
        spec.set_combination(hopper::v1::LIST);
      } else {
        result.errors.push_back(at(source, value) + "combination: '" + value.Scalar() +
                                "' is not grid or list");
      }
    } else if (key == "axes" && value.IsMap()) {
      for (const auto& axis_entry : value) {
        if (!axis_entry.first.IsScalar()) {
          result.errors.push_back(at(source, axis_entry.first) +
                                  "axes: a key must be a plain name");
          continue;
        }
        auto* axis = spec.add_axes();
        axis->set_key(axis_entry.first.Scalar());
        axis_lines.push_back(axis_entry.first.Mark().line + 1);
        const YAML::Node& values = axis_entry.second;
        if (!values.IsSequence()) {
          result.errors.push_back(at(source, values) + "axes." + axis->key() +
                                  ": expected a list of values, e.g. [0.008, 0.010]");
          continue;
        }
        const bool named = !wire::axis_value_names(axis->key()).empty();
        for (const auto& v : values) {
          const std::string text = v.IsScalar() ? v.Scalar() : std::string("?");
          if (named) {
            if (const auto value = wire::axis_value_of_name(axis->key(), text)) {
              axis->add_values(*value);
            } else {
              result.errors.push_back(at(source, v) + "axes." + axis->key() + ": '" + text +
                                      "' is not one of " +
                                      wire::axis_value_names_text(axis->key()));
            }
            continue;
          }
          try {
            axis->add_values(v.as<double>());
          } catch (const YAML::Exception&) {
            result.errors.push_back(at(source, v) + "axes." + axis->key() + ": '" + text +
                                    "' is not a number");
          }
        }
      }
    } else if (key == "seeds" && value.IsMap()) {
      read_replicates(value, source, *spec.mutable_replicates(), result.errors);
    } else if (key == "seeds") {
      result.errors.push_back(at(source, value) +
                              "seeds: expected a mapping such as {until_relative_ci: 0.02, min: 3, "
                              "max: 24}; a list of seeds is an axis (axes.seed: [1, 2, 3])");
    } else if (key == "name" || key == "scene" || key == "combination" || key == "axes") {
      result.errors.push_back(at(source, value) + key +
                              ": wrong kind of value (see docs/sweeps.md)");
    } else {
      result.errors.push_back(
          at(source, entry.first) + key + ": unknown key" +
          text::did_you_mean(key, {"name", "scene", "combination", "axes", "seeds"}) +
          " (name, scene, combination, axes, seeds)");
    }
  }
  if (scene_path.empty())
    result.errors.push_back(source + ": scene: missing (the base scene file)");
  if (!result.errors.empty()) return result;

  // "file:line: " for a key of the expansion's errors: an axis's own line, or its section's.
  const auto where = [&](const std::string& wire_key) {
    int line = 0;
    std::size_t index = 0;
    if (std::sscanf(wire_key.c_str(), "axes[%zu]", &index) == 1 && index < axis_lines.size()) {
      line = axis_lines[index];
    } else {
      const std::string section = file_key(wire_key).substr(0, file_key(wire_key).find('.'));
      const auto found = key_lines.find(section);
      if (found != key_lines.end()) line = found->second;
    }
    std::string prefix = source;
    if (line > 0) prefix.append(":").append(std::to_string(line));
    return prefix.append(": ");
  };
  const auto scene_text = read_text_file(scene_path);
  if (!scene_text) {
    // The path tried, resolved against the sweep file's folder.
    result.errors.push_back(where("scene") + "scene: " + scene_path.string() + ": " +
                            unreadable_reason(scene_path));
    return result;
  }
  const SceneKeys base = read_scene_keys(*scene_text, scene_path.string());
  result.errors = base.errors;
  for (const dem::FieldError& e : wire::scene_from_keys(base.keys, *spec.mutable_base())) {
    result.errors.push_back(scene_path.string() + ": " + e.key + ": " + e.message);
  }
  if (!result.errors.empty()) return result;

  const wire::SweepExpansion expansion = wire::expand_sweep(spec, limits);
  for (const dem::FieldError& e : expansion.errors) {
    result.errors.push_back(where(e.key) + file_key(e.key) + ": " + e.message);
  }
  for (const dem::FieldError& w : expansion.warnings) {
    result.warnings.push_back(where(w.key) + w.key + ": " + w.message);
  }
  if (result.errors.empty()) {
    result.jobs = expansion.jobs.size();
    result.spec = std::move(spec);
  }
  return result;
}

}  // namespace hopper
