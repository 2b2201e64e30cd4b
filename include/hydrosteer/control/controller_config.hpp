#pragma once
/// \file
/// Configuration-level description of a controller: which law, and its gains. The io layer
/// loads it from TOML; `make_controller` (any_controller.hpp) turns it into a controller.
/// Each gains struct publishes a Describe<> table (units, bounds, docs) like the plant's, and a
/// `kTypeName` (the `type` key of [controller]). The variant below is the one list of the
/// laws: every list of controller types (error messages, `params`, docs/configuration.md, the
/// exported scenario's comment, Python's controller_types()) is controller_type_names().

#include <string_view>
#include <variant>

#include "hydrosteer/control/abc.hpp"
#include "hydrosteer/control/absmc_do.hpp"
#include "hydrosteer/control/arc_leso.hpp"
#include "hydrosteer/control/pid.hpp"
#include "hydrosteer/control/proportional.hpp"

namespace hydrosteer::control {

/// The laws hydrosteer knows.
using ControllerConfig = std::variant<ProportionalGains, PidGains, AbcGains, AbsmcDoGains,
                                      ArcLesoGains>;

/// Every `type` of [controller], in the order of ControllerConfig ("proportional", "pid",
/// "abc", "absmc-do", "arc-leso").
[[nodiscard]] constexpr auto controller_type_names() noexcept {
  return variant_names<ControllerConfig>();
}

/// The `type` of the law `config` holds (its gains' kTypeName).
[[nodiscard]] constexpr std::string_view type_name(const ControllerConfig& config) noexcept {
  return variant_name_of(config);
}

}  // namespace hydrosteer::control
