// Numbers in messages: derived quantities to four significant digits.
#pragma once

#include <cstdio>
#include <string>

namespace dem {

inline std::string format_derived(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", value);
  return buffer;
}

}  // namespace dem
