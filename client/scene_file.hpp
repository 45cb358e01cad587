// Scene files: YAML flattened into the dotted keys of dem's scene schema, and a resolved scene
// written back as one.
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
  bool unreadable = false;  // the file could not be read at all (errors says why)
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
// Why a file cannot be read: "no such file", "a folder, not a file", or the system's reason.
std::string unreadable_reason(const std::filesystem::path& path);
// What makes a file's bytes unfit for YAML, which is UTF-8 text (a NUL byte, a byte that is not
// UTF-8, with its offset), or nothing: said plainly, before the YAML parser quotes raw bytes.
std::optional<std::string> not_yaml_text(const std::string& text);

SceneFileResult read_scene_file(const std::filesystem::path& path);
SceneFileResult read_scene_text(const std::string& yaml_text, const std::string& source_name);

// The scene with every key written out, defaults and derived values included, as a scene file
// that reads back as the same scene (the same canonical text, so the same hash and the same run
// to the bit): numbers in their shortest exact form. Of two alternative keys (surface tension or
// Bond number, content or volume ratio) it writes the one `given` holds, since the other is
// derived from it and would be refused beside it.
std::string resolved_scene_yaml(const dem::Scene& scene, const dem::RawScene& given);

}  // namespace hopper
