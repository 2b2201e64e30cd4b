#pragma once
/// \file
/// Numeric scenario keys resolved once, for campaigns: where a dotted key's value lives in a
/// `Scenario`, its unit and its admissible bounds (the same `Describe<>` rows the loader
/// validates with, found by walking `scenario_tables()`: one description of the keys).
///
/// A key of a variant table (`reference.peak_amplitude_m`) resolves only when the scenario has
/// that alternative selected; an optional table (`controller.design_plant.*`) only when it is
/// present. Integer keys (counts, seeds) are refused: campaigns sample real parameters.
///
/// Setting a value does no validation: the value's own bounds are checked against the sampled
/// distribution's support when the campaign is loaded, and the cross-field rules
/// (sim::validate) per run, since they depend on the other values.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "hydrosteer/model/parameter_table.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::sim {

/// One resolved numeric key.
struct ScenarioField {
  std::string key;   ///< dotted TOML path: "plant.load.mass_kg"
  std::string unit;  ///< SI unit of the value ("kg"; "1" for dimensionless)
  Bounds bounds;     ///< admissible values of this key alone
  std::function<double&(Scenario&)> ref;  ///< the value inside a scenario of the same shape
};

/// Resolves `dotted_key` in `scenario` (its selected alternatives and present tables). Throws
/// std::invalid_argument with a did-you-mean and the list of valid numeric keys otherwise.
[[nodiscard]] ScenarioField find_scenario_field(const Scenario& scenario,
                                                std::string_view dotted_key);

/// Every numeric key `find_scenario_field` resolves in `scenario`, in table order.
[[nodiscard]] std::vector<std::string> scenario_field_keys(const Scenario& scenario);

}  // namespace hydrosteer::sim
