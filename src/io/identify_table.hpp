#pragma once
// Private to the io layer: the [identify] table of a scenario document (identify_table.cpp),
// read by the scenario loader (config.cpp) before the scenario's rules are checked.

#include <toml++/toml.h>

#include "hydrosteer/sim/scenario.hpp"
#include "load_context.hpp"

namespace hydrosteer::io::detail {

/// Reads [identify] (if the document has it) into scenario.identify.
void load_identify_table(const toml::table& root, LoadContext& ctx, sim::Scenario& scenario);

}  // namespace hydrosteer::io::detail
