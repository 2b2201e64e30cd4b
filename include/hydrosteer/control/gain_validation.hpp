#pragma once
/// \file
/// Validation of a gains struct against its Describe<> table: a throwing form for the configure
/// step (all violations in one message, each naming the key and the valid range) and a noexcept
/// form for gain replacement on the real-time path (no strings, no allocation).

#include <stdexcept>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "hydrosteer/model/parameter_table.hpp"

namespace hydrosteer::control {

template <class Gains>
[[nodiscard]] bool gains_within_bounds(const Gains& gains) noexcept {
  for (const auto& row : Describe<Gains>::fields) {
    if (!row.bounds.contains(gains.*(row.member))) return false;
  }
  if constexpr (requires { Describe<Gains>::int_fields; }) {
    for (const auto& row : Describe<Gains>::int_fields) {
      const auto value = gains.*(row.member);
      if (value < row.lower || value > row.upper) return false;
    }
  }
  return true;
}

/// Throws std::invalid_argument("absmc-do gains: k1_per_s must lie in (0, inf] 1/s (got -1); ...").
template <class Gains>
void require_gains_within_bounds(const Gains& gains) {
  std::string message;
  for (const auto& error : validate_fields(gains, Describe<Gains>::fields)) {
    message += (message.empty() ? "" : "; ") + error.message + fmt::format(" (got {:g})", error.value);
  }
  if constexpr (requires { Describe<Gains>::int_fields; }) {
    for (const auto& row : Describe<Gains>::int_fields) {
      const auto value = gains.*(row.member);
      if (value < row.lower || value > row.upper) {
        message += (message.empty() ? "" : "; ") + std::string(row.key) + " = " +
                   std::to_string(value) + ": must lie in [" + std::to_string(row.lower) + ", " +
                   std::to_string(row.upper) + "]";
      }
    }
  }
  if (!message.empty()) {
    throw std::invalid_argument(std::string(Gains::kTypeName) + " gains: " + message);
  }
}

}  // namespace hydrosteer::control
