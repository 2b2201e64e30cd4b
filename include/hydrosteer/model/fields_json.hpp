#pragma once
/// \file
/// The one JSON writer of a described struct: every row of `Describe<S>`, by its key, in row
/// order; a choice as its spelling, a real as a number (null when not finite: JSON has no NaN
/// or infinity), anything else (integers, switches, texts) as itself. summary.json's settings,
/// gains files, metrics.json's and summary.json's metrics and the runtime settings all write
/// through it. `Json` is the JSON value type (nlohmann::json); the model layer names no
/// library.

#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>

#include "hydrosteer/model/parameter_table.hpp"

namespace hydrosteer {

template <class Json, class S>
[[nodiscard]] Json fields_to_json(const S& object) {
  Json out = Json::object();
  for_each_field<S>([&](const auto& row) {
    const auto& value = object.*(row.member);
    if constexpr (requires { row.names; }) {
      out[std::string(row.key)] = std::string(row.names[static_cast<std::size_t>(value)]);
    } else if constexpr (std::is_floating_point_v<std::decay_t<decltype(value)>>) {
      out[std::string(row.key)] = std::isfinite(value) ? Json(value) : Json();
    } else {
      out[std::string(row.key)] = value;
    }
  });
  return out;
}

}  // namespace hydrosteer
