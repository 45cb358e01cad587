// Numbers in the client's tables and messages: `digits` significant digits, shortest form.
#pragma once

#include <cstdio>
#include <string>

#include "wire/sweep_expansion.hpp"

namespace hopper {

inline std::string significant(double value, int digits = 4) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

// A sweep parameter's value: the name of an enumerated key's value ("walls"), else a number.
inline std::string parameter_text(const std::string& key, double value, int digits = 4) {
  return wire::axis_value_names(key).empty() ? significant(value, digits)
                                             : wire::axis_value_text(key, value);
}

}  // namespace hopper
