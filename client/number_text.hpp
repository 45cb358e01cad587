// Numbers in the client's tables and messages: `digits` significant digits, shortest form; sweep
// parameters by name where their key is enumerated.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "text/number_text.hpp"
#include "wire/sweep_expansion.hpp"

namespace hopper {

using wire::parameter_text;

// The same in JSON: the name as a string, a whole-number key's value as an integer (seed 3, not
// 3.0), else the number itself (every digit).
inline nlohmann::ordered_json parameter_json(const std::string& key, double value) {
  if (!wire::axis_value_names(key).empty()) return wire::axis_value_text(key, value);
  if (wire::whole_number_key(key)) return static_cast<std::int64_t>(value);
  return value;
}

}  // namespace hopper
