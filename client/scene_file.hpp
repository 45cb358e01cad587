// Reading scene files: YAML flattened into the dotted keys of dem's scene schema.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "dem/scene.hpp"

namespace hopper {

struct SceneFileResult {
  std::optional<dem::Scene> scene;
  // "file:line: key: message" for every problem, YAML syntax and schema alike.
  std::vector<std::string> errors;
  // The same form, for a valid scene outside a model's fitted range.
  std::vector<std::string> warnings;
};

// The dotted keys of a scene file before validation, with the line of each.
struct SceneKeys {
  bool read = false;  // the text is a YAML mapping (errors may still name single keys)
  dem::RawScene keys;
  std::map<std::string, int> lines;
  std::set<std::string> malformed;  // present but not a scalar (already in errors)
  std::vector<std::string> errors;  // YAML syntax and structure, "file:line: message"
};
SceneKeys read_scene_keys(const std::string& yaml_text, const std::string& source_name);

// A whole text file, or nothing if it cannot be read.
std::optional<std::string> read_text_file(const std::filesystem::path& path);

SceneFileResult read_scene_file(const std::filesystem::path& path);
SceneFileResult read_scene_text(const std::string& yaml_text, const std::string& source_name);

}  // namespace hopper
