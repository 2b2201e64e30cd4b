#pragma once
// Private to the analysis layer: controller gains -> JSON, key by key from the gains'
// Describe<> rows, with the type name under "type". The reader of the same format is
// io::parse_gains_json (io/gains_file.hpp: file:line errors).

#include <nlohmann/json.hpp>

#include <string>
#include <variant>

#include "hydrosteer/control/controller_config.hpp"
#include "hydrosteer/model/fields_json.hpp"

namespace hydrosteer::analysis::detail {

using hydrosteer::fields_to_json;  // model/fields_json.hpp

template <class G>
nlohmann::json gains_to_json(const G& gains) {
  nlohmann::json out = fields_to_json<nlohmann::json>(gains);
  out["type"] = std::string(G::kTypeName);
  return out;
}

inline nlohmann::json config_to_json(const control::ControllerConfig& config) {
  return std::visit([](const auto& g) { return gains_to_json(g); }, config);
}

}  // namespace hydrosteer::analysis::detail
