#pragma once
/// \file
/// The "did you mean" of every key and name hydrosteer reads: the io loaders' messages and the
/// sim layer's scenario keys (sim::find_scenario_field) use this one function.

#include <span>
#include <string_view>

namespace hydrosteer {

/// The candidate nearest to `key` by edit distance (case-insensitive Levenshtein), if it is a
/// plausible misspelling: distance at most a third of the key's length, at least 1, at most 3.
/// Empty otherwise.
[[nodiscard]] std::string_view closest_key(std::string_view key,
                                           std::span<const std::string_view> candidates);

}  // namespace hydrosteer
