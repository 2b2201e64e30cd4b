#pragma once
/// \file
/// Validation of a gains struct against its Describe<> table: a throwing form for the configure
/// step (all violations in one message, each naming the key and the valid range) and a noexcept
/// form for gain replacement on the real-time path (no strings, no allocation).

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "hydrosteer/model/parameter_table.hpp"

namespace hydrosteer::control {

/// True when every value of `gains` lies within its Describe<> row (the real-time form:
/// noexcept, no allocation, the rows unrolled at compile time).
template <class Gains>
[[nodiscard]] bool gains_within_bounds(const Gains& gains) noexcept {
  return fields_within_bounds(gains);
}

/// Every value of `gains` outside its Describe<> row's bounds (keys are the gains' own keys).
template <class Gains>
[[nodiscard]] std::vector<FieldError> bound_errors(const Gains& gains) {
  return validate_fields(gains);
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
