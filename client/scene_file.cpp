#include "scene_file.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace hopper {
namespace {

struct Flattened {
  dem::RawScene values;
  std::map<std::string, int> lines;  // 1-based line of each key
  std::set<std::string> seen;        // keys and sections met so far
  std::set<std::string> malformed;   // present, but not a scalar (already reported)
  std::vector<std::string> errors;
};

void flatten(const YAML::Node& node, const std::string& prefix, const std::string& source,
             Flattened& out) {
  for (const auto& entry : node) {
    const int line = entry.first.Mark().line + 1;
    const std::string where = source + ":" + std::to_string(line) + ": ";
    if (!entry.first.IsScalar()) {
      out.errors.push_back(where + "a key must be a plain name");
      continue;
    }
    const std::string name = entry.first.Scalar();
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    const YAML::Node& value = entry.second;
    // A key (or a whole section) given twice would otherwise be merged or overwritten silently.
    if (!out.seen.insert(key).second) {
      out.errors.push_back(where + key + ": given twice");
      continue;
    }
    if (value.IsMap()) {
      flatten(value, key, source, out);
    } else if (value.IsScalar()) {
      out.values[key] = value.Scalar();
      out.lines[key] = line;
    } else {
      out.errors.push_back(where + key + ": expected a single value or a mapping");
      out.malformed.insert(key);
    }
  }
}

}  // namespace

SceneKeys read_scene_keys(const std::string& yaml_text, const std::string& source) {
  SceneKeys out;
  if (const auto problem = not_yaml_text(yaml_text)) {
    out.errors.push_back(source + ": " + *problem + "; a scene file is YAML text");
    return out;
  }
  Flattened flat;
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    if (!root.IsMap()) {
      out.errors.push_back(source + ": a scene file is a YAML mapping of keys");
      return out;
    }
    flatten(root, "", source, flat);
  } catch (const YAML::Exception& e) {
    out.errors.push_back(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
    return out;
  }
  out.read = true;
  out.keys = std::move(flat.values);
  out.lines = std::move(flat.lines);
  out.malformed = std::move(flat.malformed);
  out.errors = std::move(flat.errors);
  return out;
}

SceneFileResult read_scene_text(const std::string& yaml_text, const std::string& source) {
  SceneFileResult result;
  SceneKeys flat = read_scene_keys(yaml_text, source);
  if (!flat.read) {
    result.errors = flat.errors;
    return result;
  }
  result.errors = flat.errors;
  dem::SceneParseResult parsed = dem::parse_scene(flat.keys);
  auto located = [&](const dem::FieldError& problem) {
    std::string text = source;
    if (auto line = flat.lines.find(problem.key); line != flat.lines.end()) {
      text += ':';
      text += std::to_string(line->second);
    }
    return text + ": " + problem.key + ": " + problem.message;
  };
  for (const dem::FieldError& error : parsed.errors) {
    if (flat.malformed.count(error.key)) continue;  // reported above, not also as missing
    result.errors.push_back(located(error));
  }
  for (const dem::FieldError& warning : parsed.warnings)
    result.warnings.push_back(located(warning));
  if (result.errors.empty()) result.scene = parsed.scene;
  return result;
}

std::optional<std::string> read_text_file(const std::filesystem::path& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string unreadable_reason(const std::filesystem::path& path) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (status.type() == std::filesystem::file_type::not_found) return "no such file";
  if (status.type() == std::filesystem::file_type::directory) return "a folder, not a file";
  if (error) return error.message();
  if (status.type() != std::filesystem::file_type::regular) return "not a regular file";
  return "cannot be read (permission denied?)";
}

std::optional<std::string> not_yaml_text(const std::string& text) {
  const auto byte_at = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char lead = byte_at(i);
    if (lead == 0) return "not a text file: byte " + std::to_string(i) + " is 0";
    // The length of a UTF-8 sequence from its first byte; 0 for a byte no sequence starts with.
    const std::size_t length = lead < 0x80                    ? 1
                               : lead >= 0xC2 && lead <= 0xDF ? 2
                               : lead >= 0xE0 && lead <= 0xEF ? 3
                               : lead >= 0xF0 && lead <= 0xF4 ? 4
                                                              : 0;
    bool valid = length > 0 && i + length <= text.size();
    for (std::size_t k = 1; valid && k < length; ++k) valid = (byte_at(i + k) & 0xC0) == 0x80;
    if (!valid) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02X", lead);
      return "not UTF-8 text: byte " + std::to_string(i) + " (" + hex +
             ") is not part of a UTF-8 character";
    }
    i += length;
  }
  return std::nullopt;
}

SceneFileResult read_scene_file(const std::filesystem::path& path) {
  const auto text = read_text_file(path);
  if (!text) {
    SceneFileResult result;
    result.errors.push_back(path.string() + ": " + unreadable_reason(path));
    result.unreadable = true;
    return result;
  }
  return read_scene_text(*text, path.string());
}

std::string resolved_scene_yaml(const dem::Scene& scene, const dem::RawScene& given) {
  std::map<std::string, std::string> alternative;
  std::set<std::string> derived;
  for (const dem::FieldDoc& doc : dem::scene_field_docs()) {
    if (!doc.alternative.empty()) alternative[doc.key] = doc.alternative;
    if (doc.derived) derived.insert(doc.key);
  }
  YAML::Node root;
  root["name"] = scene.name;
  std::istringstream lines(dem::canonical_scene_text(scene));
  for (std::string line; std::getline(lines, line);) {
    const std::size_t equals = line.find('=');
    const std::string key = line.substr(0, equals);
    const std::string value = line.substr(equals + 1);
    const auto other = alternative.find(key);
    if (other != alternative.end() && !given.contains(key) && given.contains(other->second)) {
      continue;
    }
    // A derived key at 0 is one the scene's models do not use (the Young's modulus of a linear
    // spring): written, it would be refused as out of range.
    if (derived.contains(key) && !given.contains(key) && value == "0") continue;
    std::vector<std::string> path;
    for (std::size_t start = 0, dot; start <= key.size(); start = dot + 1) {
      dot = std::min(key.find('.', start), key.size());
      path.push_back(key.substr(start, dot - start));
    }
    // Each level's node is a handle into the tree: assigning to it sets the value in place.
    YAML::Node node = root;
    for (std::size_t level = 0; level + 1 < path.size(); ++level) node.reset(node[path[level]]);
    node[path.back()] = value;
  }
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

}  // namespace hopper
