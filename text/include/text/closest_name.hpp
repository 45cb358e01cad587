// "Did you mean": the known name closest to a mistyped one, for the messages that refuse a name.
#pragma once

#include <algorithm>
#include <numeric>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace text {

// Edits (insert, delete, replace, swap two neighbours) that turn a into b: the optimal string
// alignment distance.
inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  std::iota(d[0].begin(), d[0].end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t replace = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + replace});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

// The name a typo most likely meant: the closest within a quarter of the word's length (at least
// two edits), also matching a dotted name by its last part (`outlet_width_m` means
// `hopper.outlet_width_m`). Nothing when none is that close, or for a word so long that it is
// not a typo.
inline std::optional<std::string> closest_name(std::string_view word,
                                               const std::vector<std::string>& names) {
  constexpr std::size_t kLongestWord = 200;
  if (word.empty() || word.size() > kLongestWord) return std::nullopt;
  const std::size_t allowed = std::max<std::size_t>(2, word.size() / 4);
  std::optional<std::string> best;
  std::size_t best_distance = allowed + 1;
  for (const std::string& name : names) {
    std::size_t distance = edit_distance(word, name);
    if (const auto dot = name.rfind('.'); dot != std::string::npos && word.find('.') == word.npos) {
      distance = std::min(distance, edit_distance(word, std::string_view(name).substr(dot + 1)));
    }
    if (distance < best_distance) {
      best_distance = distance;
      best = name;
    }
  }
  return best;
}

// "; did you mean 'NAME'?" for the closest name, or "".
inline std::string did_you_mean(std::string_view word, const std::vector<std::string>& names) {
  const auto name = closest_name(word, names);
  return name ? "; did you mean '" + *name + "'?" : std::string();
}

}  // namespace text
