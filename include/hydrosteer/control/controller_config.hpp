#pragma once
/// \file
/// Configuration-level description of a controller: which law, and its gains. The io layer
/// loads it from TOML; `make_controller` (any_controller.hpp) turns it into a controller.
/// Each gains struct publishes a FieldInfo table (units, bounds, docs) like the plant's, and a
/// `kTypeName` (the `type` key of [controller]).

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

}  // namespace hydrosteer::control
