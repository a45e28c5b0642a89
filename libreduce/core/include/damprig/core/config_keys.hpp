// Unknown keys in the configuration files (DEM case, sweep, beam, campaign): refused with the
// nearest known key, so that a mistyped key ('diamter_m') is not silently ignored.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "damprig/core/error.hpp"

namespace damprig {

// Levenshtein distance: insertions, deletions and substitutions, one edit each.
std::size_t edit_distance(std::string_view a, std::string_view b);

// The known key nearest to `key` (within a third of its length, at least 2 edits), or "" when none
// is.
std::string nearest_key(std::string_view key, std::span<const std::string_view> known);

// "unknown key 'diamter_m' in [particles] (did you mean 'diameter_m'?; known: count, diameter_m,
// ...)".
std::string unknown_key_message(std::string_view key,
                                std::string_view table,
                                std::span<const std::string_view> known);

// Throws damprig::Error "FILE:LINE: unknown key ..." for the first key of a parsed TOML table
// (toml++'s toml::table; a template so that core does not depend on the parser) not in `known`.
template <typename TomlTable>
void refuse_unknown_keys(const TomlTable& table,
                         const std::string& file,
                         std::string_view table_name,
                         std::span<const std::string_view> known) {
  for (const auto& [key, node] : table) {
    bool found = false;
    for (std::string_view k : known) found = found || k == key.str();
    if (!found) {
      throw Error(file + ":" + std::to_string(key.source().begin.line) + ": " +
                  unknown_key_message(key.str(), table_name, known));
    }
  }
}

}  // namespace damprig
