// Text inside XML or HTML markup (the report figures' SVG, the dashboard's login page), escaped
// once in one way.
#pragma once

#include <string>
#include <string_view>

namespace text {

// & < > " ' as entities; the control characters XML 1.0 forbids outright (all below 0x20 but tab
// and newline), escaped or not, as spaces.
inline std::string escape_markup(std::string_view text) {
  std::string escaped;
  escaped.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        escaped += "&amp;";
        break;
      case '<':
        escaped += "&lt;";
        break;
      case '>':
        escaped += "&gt;";
        break;
      case '"':
        escaped += "&quot;";
        break;
      case '\'':
        escaped += "&apos;";
        break;
      default:
        escaped += (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') ? ' ' : c;
    }
  }
  return escaped;
}

}  // namespace text
