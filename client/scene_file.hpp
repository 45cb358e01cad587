// Reading scene files: YAML flattened into the dotted keys of dem's scene schema.
#pragma once

#include <filesystem>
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

SceneFileResult read_scene_file(const std::filesystem::path& path);
SceneFileResult read_scene_text(const std::string& yaml_text, const std::string& source_name);

}  // namespace hopper
