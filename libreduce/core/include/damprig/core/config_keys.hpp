// Unknown keys in the configuration files (DEM case, sweep, beam, campaign): refused with the
// nearest known key, so that a mistyped key ('diamter_m') is not silently ignored.
#pragma once

#include <span>
#include <string>
#include <string_view>

namespace damprig {

// Levenshtein distance: insertions, deletions and substitutions, one edit each.
std::size_t edit_distance(std::string_view a, std::string_view b);

// The known key nearest to `key` (within a third of its length, at least 2 edits), or "" when none is.
std::string nearest_key(std::string_view key, std::span<const std::string_view> known);

// "unknown key 'diamter_m' in [particles] (did you mean 'diameter_m'?; known: count, diameter_m, ...)".
std::string unknown_key_message(std::string_view key, std::string_view table,
                                std::span<const std::string_view> known);

}  // namespace damprig
