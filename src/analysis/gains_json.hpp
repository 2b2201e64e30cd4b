#pragma once
// Private to the analysis layer: controller gains -> JSON, key by key from the gains'
// Describe<> rows, with the type name under "type". The reader of the same format is
// io::parse_gains_json (io/gains_file.hpp: file:line errors).

#include <nlohmann/json.hpp>

#include <string>
#include <variant>

#include "hydrosteer/control/controller_config.hpp"

namespace hydrosteer::analysis::detail {

using hydrosteer::for_each_field;  // model/parameter_table.hpp

template <class G>
nlohmann::json gains_to_json(const G& gains) {
  nlohmann::json out = nlohmann::json::object();
  out["type"] = std::string(G::kTypeName);
  for_each_field<G>([&](const auto& row) {
    const auto& value = gains.*(row.member);
    if constexpr (requires { row.names; }) {
      out[std::string(row.key)] = std::string(row.names[static_cast<std::size_t>(value)]);
    } else {
      out[std::string(row.key)] = value;
    }
  });
  return out;
}

inline nlohmann::json config_to_json(const control::ControllerConfig& config) {
  return std::visit([](const auto& g) { return gains_to_json(g); }, config);
}

}  // namespace hydrosteer::analysis::detail
