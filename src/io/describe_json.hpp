#pragma once
// Private to the io layer: any described struct as a JSON object, key by key from its
// Describe<> table (non-finite numbers become null: JSON has no infinity).

#include <cmath>
#include <variant>

#include <nlohmann/json.hpp>

#include "table_loader.hpp"

namespace hydrosteer::io::detail {

template <class S>
[[nodiscard]] nlohmann::json to_json(const S& object) {
  nlohmann::json out = nlohmann::json::object();
  const auto put = [&](const auto& row) {
    using Row = std::decay_t<decltype(row)>;
    const auto& value = object.*(row.member);
    if constexpr (requires { row.names; }) {  // a choice: its spelling
      (void)sizeof(Row);
      out[std::string(row.key)] = std::string(row.names[static_cast<std::size_t>(value)]);
    } else if constexpr (std::is_same_v<std::decay_t<decltype(value)>, double>) {
      out[std::string(row.key)] = std::isfinite(value) ? nlohmann::json(value) : nlohmann::json();
    } else {
      out[std::string(row.key)] = value;
    }
  };
  for_each_field<S>(put);
  return out;
}

/// A variant alternative as {"<selector>": name, fields...}.
template <class Variant>
[[nodiscard]] nlohmann::json variant_to_json(const Variant& variant, std::string_view selector) {
  return std::visit(
      [&](const auto& alt) {
        nlohmann::json out = to_json(alt);
        out[std::string(selector)] = std::string(variant_name<std::decay_t<decltype(alt)>>());
        return out;
      },
      variant);
}

}  // namespace hydrosteer::io::detail
