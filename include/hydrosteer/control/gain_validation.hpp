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

/// True when every value of `gains` lies within its Describe<> row and every real one within
/// kMaxGainMagnitude (the real-time form: noexcept, no allocation, the rows unrolled at compile
/// time).
template <class Gains>
[[nodiscard]] bool gains_within_bounds(const Gains& gains) noexcept {
  bool ok = fields_within_bounds(gains);
  for_each_field<Gains>([&](const auto& row) {
    if constexpr (requires { row.bounds; }) {
      ok = ok && std::abs(gains.*(row.member)) <= kMaxGainMagnitude;
    }
  });
  return ok;
}

/// Every value of `gains` outside its Describe<> row's bounds, in row order, then every real one
/// beyond kMaxGainMagnitude (keys are the gains' own keys).
template <class Gains>
[[nodiscard]] std::vector<FieldError> bound_errors(const Gains& gains) {
  std::vector<FieldError> errors = validate_fields(gains);
  for_each_field<Gains>([&](const auto& row) {
    if constexpr (requires { row.bounds; }) {
      const double value = gains.*(row.member);
      if (row.bounds.contains(value) && !(std::abs(value) <= kMaxGainMagnitude)) {
        errors.push_back({std::string(row.key), value,
                          fmt::format("{} must be at most {:g} {} (no gain is meant beyond that)",
                                      row.key, kMaxGainMagnitude, row.unit)});
      }
    }
  });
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
