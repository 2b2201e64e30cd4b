#pragma once
/// \file
/// A scenario written back as TOML in the layout load_scenario reads (every key explicit;
/// an infinite disturbance window end is left out, which is how a file says "always").
/// Used for the round-trip tests and by `hydrosteer params --toml` (the defaults as a file).

#include <string>

#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::io {

[[nodiscard]] std::string scenario_to_toml(const sim::Scenario& scenario);

}  // namespace hydrosteer::io
