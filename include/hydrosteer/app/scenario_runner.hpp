#pragma once
/// \file
/// `hydrosteer simulate`'s run: the scenario's assembly (sim/assembly.hpp) run once through
/// analysis::run, the same path `reproduce` takes, with the trace recorded. The scenario is
/// checked with sim::validate first (io::InputError naming the key: the rules the loader
/// applies, for a scenario changed after loading); the run itself never throws and reports
/// divergence through its status.

#include <string>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::app {

/// Runs the scenario once (closed loop, or open loop if it says so) with the trace recorded.
/// `inputs` are the CSV samples the loader read (io::load_scenario).
[[nodiscard]] analysis::RunOutcome run_scenario(const sim::Scenario& scenario,
                                                const sim::LoadedInputs& inputs = {});

}  // namespace hydrosteer::app
