#pragma once
// Private to the analysis layer: controller gains <-> JSON, key by key from the gains'
// Describe<> tables (fields, int_fields, choices), with the type name under "type".

#include <nlohmann/json.hpp>

#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <variant>

#include "hydrosteer/control/controller_config.hpp"

namespace hydrosteer::analysis::detail {

using hydrosteer::for_each_row;  // model/parameter_table.hpp
using hydrosteer::for_each_table;

template <class G>
nlohmann::json gains_to_json(const G& gains) {
  nlohmann::json out = nlohmann::json::object();
  out["type"] = std::string(G::kTypeName);
  for_each_table<G>([&](const auto& rows) {
    for_each_row(rows, [&](const auto& row) {
      const auto& value = gains.*(row.member);
      if constexpr (requires { row.names; }) {
        out[std::string(row.key)] = std::string(row.names[static_cast<std::size_t>(value)]);
      } else {
        out[std::string(row.key)] = value;
      }
    });
  });
  return out;
}

inline nlohmann::json config_to_json(const control::ControllerConfig& config) {
  return std::visit([](const auto& g) { return gains_to_json(g); }, config);
}

/// Reads one controller object; `where` names the file and entry in error messages. Unknown
/// keys, wrong types and unknown choice names throw std::invalid_argument.
template <class G>
G gains_from_json(const nlohmann::json& object, const std::string& where) {
  G gains{};
  std::size_t used = 1;  // "type"
  for_each_table<G>([&](const auto& rows) {
    for_each_row(rows, [&](const auto& row) {
      const std::string key(row.key);
      if (!object.contains(key)) return;  // missing keys keep their defaults
      ++used;
      const auto& v = object.at(key);
      using Value = std::decay_t<decltype(gains.*(row.member))>;
      if constexpr (requires { row.names; }) {
        if (!v.is_string()) throw std::invalid_argument(where + ": '" + key + "' must be a string");
        const auto name = v.get<std::string>();
        bool found = false;
        std::string valid;
        for (std::size_t i = 0; i < row.names.size(); ++i) {
          valid += (i ? ", '" : "'") + std::string(row.names[i]) + "'";
          if (row.names[i] == name) {
            gains.*(row.member) = static_cast<Value>(i);
            found = true;
          }
        }
        if (!found) {
          throw std::invalid_argument(where + ": '" + key + "' = '" + name + "'; valid: " + valid);
        }
      } else if constexpr (std::is_same_v<Value, double>) {
        if (!v.is_number()) throw std::invalid_argument(where + ": '" + key + "' must be a number");
        gains.*(row.member) = v.get<double>();
        if (!row.bounds.contains(gains.*(row.member))) {
          throw std::invalid_argument(where + ": '" + key + "' must lie in " +
                                      row.bounds.describe() + " " + std::string(row.unit));
        }
      } else if constexpr (std::is_same_v<Value, bool>) {
        if (!v.is_boolean()) throw std::invalid_argument(where + ": '" + key + "' must be true/false");
        gains.*(row.member) = v.get<bool>();
      } else {
        if (!v.is_number_integer()) {
          throw std::invalid_argument(where + ": '" + key + "' must be an integer");
        }
        const auto i = v.get<long long>();
        if (i < static_cast<long long>(row.lower) || i > static_cast<long long>(row.upper)) {
          throw std::invalid_argument(where + ": '" + key + "' must lie in [" +
                                      std::to_string(row.lower) + ", " +
                                      std::to_string(row.upper) + "]");
        }
        gains.*(row.member) = static_cast<Value>(i);
      }
    });
  });
  if (used != object.size()) {
    for (const auto& item : object.items()) {
      const std::string& key = item.key();  // not a structured binding: clang 14 cannot capture one
      bool known = key == "type";
      for_each_table<G>([&](const auto& rows) {
        for_each_row(rows, [&](const auto& row) { known = known || key == row.key; });
      });
      if (!known) {
        throw std::invalid_argument(where + ": unknown key '" + key + "' for controller type '" +
                                    std::string(G::kTypeName) + "'");
      }
    }
  }
  return gains;
}

template <std::size_t I = 0>
control::ControllerConfig config_from_json(const nlohmann::json& object, const std::string& where,
                                           std::string valid = {}) {
  if constexpr (I == std::variant_size_v<control::ControllerConfig>) {
    throw std::invalid_argument(where + ": 'type' must be one of " + valid);
  } else {
    using G = std::variant_alternative_t<I, control::ControllerConfig>;
    if (!object.is_object() || !object.contains("type") || !object.at("type").is_string()) {
      throw std::invalid_argument(where + ": each controller needs a string 'type'");
    }
    if (object.at("type").get<std::string>() == G::kTypeName) {
      return control::ControllerConfig{gains_from_json<G>(object, where)};
    }
    return config_from_json<I + 1>(object, where,
                                   valid + (I ? ", '" : "'") + std::string(G::kTypeName) + "'");
  }
}

}  // namespace hydrosteer::analysis::detail
