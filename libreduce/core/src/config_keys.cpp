#include "damprig/core/config_keys.hpp"

#include <algorithm>
#include <numeric>
#include <vector>

namespace damprig {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  // One row of the dynamic-programming table at a time.
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string nearest_key(std::string_view key, std::span<const std::string_view> known) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, key.size() / 3) + 1;
  for (std::string_view k : known) {
    const std::size_t d = edit_distance(key, k);
    if (d < best_distance) {
      best_distance = d;
      best = std::string(k);
    }
  }
  return best;
}

std::string unknown_key_message(std::string_view key,
                                std::string_view table,
                                std::span<const std::string_view> known) {
  std::string text = "unknown key '" + std::string(key) + "'";
  if (!table.empty()) text += " in [" + std::string(table) + "]";
  const std::string nearest = nearest_key(key, known);
  text += " (";
  if (!nearest.empty()) text += "did you mean '" + nearest + "'?; ";
  text += "known:";
  bool first = true;
  for (std::string_view k : known) {
    text += (first ? " " : ", ") + std::string(k);
    first = false;
  }
  return text + ")";
}

}  // namespace damprig
