#pragma once
/// \file
/// `hydrosteer simulate`'s run: the scenario's assembly (sim/assembly.hpp) run once through
/// analysis::run, the same path `reproduce` takes, with the trace recorded. The scenario is
/// checked with sim::validate first (io::InputError naming the key: the rules the loader
/// applies, for a scenario changed after loading); the run itself never throws and reports
/// divergence through its status.

#include <string>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::app {

/// The scenario's experiment (analysis::make_experiment: the assembly with CVODE); a scenario
/// the assembly rejects is an io::InputError placed by app::assembly_refusal (at the key `where`
/// knows, else in the scenario's name).
[[nodiscard]] analysis::Experiment experiment(const sim::Scenario& scenario,
                                              const sim::LoadedInputs& inputs = {},
                                              const io::KeyPositions* where = nullptr);

/// Runs the experiment's scenario once, as the overload below does, on the experiment given
/// (`simulate` checks and runs one assembly, instead of building it twice).
[[nodiscard]] analysis::RunOutcome run_scenario(const analysis::Experiment& experiment,
                                                bool record_trace = true);

/// Runs the scenario once (closed loop, or open loop if it says so), with the trace recorded
/// unless `record_trace` is false (`simulate --trace none`: no trace file needs it, and the
/// run's metrics and sample count do not). `inputs` are the CSV samples the loader read
/// (io::load_scenario).
[[nodiscard]] analysis::RunOutcome run_scenario(const sim::Scenario& scenario,
                                                const sim::LoadedInputs& inputs = {},
                                                bool record_trace = true);

}  // namespace hydrosteer::app
