// Numbers in the client's tables and messages: `digits` significant digits, shortest form.
#pragma once

#include <cstdio>
#include <string>

namespace hopper {

inline std::string significant(double value, int digits = 4) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

}  // namespace hopper
