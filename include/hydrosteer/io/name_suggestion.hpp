#pragma once
/// \file
/// The "did you mean" of names read above the model layer (the CLI's subcommand names): the
/// one rule of every loader's suggestion, hydrosteer::closest_key, behind an io function.

#include <span>
#include <string>
#include <string_view>

namespace hydrosteer::io {

/// The candidate a misspelt `word` most likely meant (closest_key), or empty.
[[nodiscard]] std::string nearest_name(std::string_view word,
                                       std::span<const std::string_view> candidates);

}  // namespace hydrosteer::io
