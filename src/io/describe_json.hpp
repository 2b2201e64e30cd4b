#pragma once
// Private to the io layer: any described struct as a JSON object, key by key from its
// Describe<> table (non-finite numbers become null: JSON has no infinity).

#include <variant>

#include <nlohmann/json.hpp>

#include "hydrosteer/model/fields_json.hpp"
#include "table_loader.hpp"

namespace hydrosteer::io::detail {

/// Any described struct (model/fields_json.hpp, the one writer).
template <class S>
[[nodiscard]] nlohmann::json to_json(const S& object) {
  return fields_to_json<nlohmann::json>(object);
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
