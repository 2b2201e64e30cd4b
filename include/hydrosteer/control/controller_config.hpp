#pragma once
/// \file
/// Configuration-level description of a controller: which law, and its gains. The io layer
/// loads it from TOML; `make_controller` (any_controller.hpp) turns it into a controller.
/// Each gains struct publishes a FieldInfo table (units, bounds, docs) like the plant's.

#include <string_view>
#include <variant>

#include "hydrosteer/control/proportional.hpp"

namespace hydrosteer::control {

/// The laws hydrosteer knows; extended as controllers land.
using ControllerConfig = std::variant<ProportionalGains>;

}  // namespace hydrosteer::control
