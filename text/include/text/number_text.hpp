// Numbers as text, in one place for every library and program of hopper: the shortest text that
// reads back as the same double (scene files, keys, exact bounds), and a number of significant
// digits as printf's %.Ng writes them (messages and tables). Header-only: the solver and the fits
// share it without depending on each other.
#pragma once

#include <charconv>
#include <cstdio>
#include <string>

namespace text {

inline std::string shortest(double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return ec == std::errc() ? std::string(buffer, end) : std::string("?");
}

inline std::string significant(double value, int digits) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

// Four significant digits: a measured or fitted figure in a table or message, where more digits
// would be noise.
inline std::string figure(double value) {
  return significant(value, 4);
}

}  // namespace text
