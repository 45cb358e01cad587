// Numbers in the fits' refusal messages: six significant digits, enough to recognise a value.
#pragma once

#include <sstream>
#include <string>

namespace analysis {

inline std::string format_number(double value) {
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}

}  // namespace analysis
