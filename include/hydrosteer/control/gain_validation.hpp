#pragma once
/// \file
/// Validation of a gains struct against its Describe<> table: a throwing form for the configure
/// step (all violations in one message, each naming the key and the valid range) and a noexcept
/// form for gain replacement on the real-time path (no strings, no allocation).

#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "hydrosteer/model/parameter_table.hpp"

namespace hydrosteer::control {

/// No gain of a controller here is meant beyond this magnitude in its SI unit: the largest
/// defaults are 1e6 (the ABC's adaptation rates, 1/m^2), and the laws multiply up to three
/// gains, which stays finite (1e36) far inside a double's range. A value beyond it cannot be
/// right: a typo or an attack (gains of 1e300 made a running loop's command switch between its
/// limits every few ticks, with no fault). Every gains table is held to it (bound_errors).
inline constexpr double kMaxGainMagnitude = 1.0e12;

template <class Gains>
[[nodiscard]] bool gains_within_bounds(const Gains& gains) noexcept {
  for (const auto& row : Describe<Gains>::fields) {
    const double value = gains.*(row.member);
    if (!row.bounds.contains(value) || !(std::abs(value) <= kMaxGainMagnitude)) return false;
  }
  if constexpr (requires { Describe<Gains>::int_fields; }) {
    for (const auto& row : Describe<Gains>::int_fields) {
      const auto value = gains.*(row.member);
      if (value < row.lower || value > row.upper) return false;
    }
  }
  return true;
}

/// Every value of `gains` outside its Describe<> row's bounds (keys are the gains' own keys).
template <class Gains>
[[nodiscard]] std::vector<FieldError> bound_errors(const Gains& gains) {
  std::vector<FieldError> errors = validate_fields(gains, Describe<Gains>::fields);
  for (const auto& row : Describe<Gains>::fields) {
    const double value = gains.*(row.member);
    if (row.bounds.contains(value) && !(std::abs(value) <= kMaxGainMagnitude)) {
      errors.push_back({std::string(row.key), value,
                        fmt::format("{} must be at most {:g} {} (no gain is meant beyond that)",
                                    row.key, kMaxGainMagnitude, row.unit)});
    }
  }
  if constexpr (requires { Describe<Gains>::int_fields; }) {
    for (const auto& row : Describe<Gains>::int_fields) {
      const auto value = gains.*(row.member);
      if (value < row.lower || value > row.upper) {
        errors.push_back({std::string(row.key), static_cast<double>(value),
                          std::string(row.key) + " must lie in [" + std::to_string(row.lower) +
                              ", " + std::to_string(row.upper) + "]"});
      }
    }
  }
  return errors;
}

/// The configure step's form: throws std::invalid_argument("pid gains: <message> (got <value>);
/// ...") when `errors` is not empty. The loader reports the same errors with file:line:key.
inline void throw_if_invalid(std::string_view type_name, const std::vector<FieldError>& errors) {
  if (errors.empty()) return;
  std::string message;
  for (const auto& error : errors) {
    message += (message.empty() ? "" : "; ") + error.message + fmt::format(" (got {:g})", error.value);
  }
  throw std::invalid_argument(std::string(type_name) + " gains: " + message);
}

/// Throws std::invalid_argument("absmc-do gains: k1_per_s must lie in (0, inf] 1/s (got -1); ...").
template <class Gains>
void require_gains_within_bounds(const Gains& gains) {
  throw_if_invalid(Gains::kTypeName, bound_errors(gains));
}

}  // namespace hydrosteer::control
