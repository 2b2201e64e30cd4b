#pragma once
/// \file
/// The budget of a scenario's traced run (sim::run_budget) against this machine's memory
/// budget, and a rough run time measured on this machine: what `simulate` refuses before any
/// work and what `check` reports. docs/cli.md, "Guarantees", states the policy.

#include <string>

#include "hydrosteer/io/error.hpp"
#include "hydrosteer/sim/run_budget.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::io {

/// A trace is kept in memory during a run: at most 2 GiB of it, and at most half the physical
/// memory on a smaller machine.
inline constexpr double kMaxTraceMemoryBytes = 2.0 * 1024.0 * 1024.0 * 1024.0;

/// min(kMaxTraceMemoryBytes, half the physical memory).
[[nodiscard]] double trace_memory_budget_bytes();

struct ScenarioBudget {
  sim::RunBudget run;
  /// Plant integration cost per control period, measured now over a short stretch at rest
  /// with the scenario's plant and settings (s); 0 if the settings are invalid.
  double seconds_per_period = 0.0;
  double estimated_seconds = 0.0;      ///< periods x seconds_per_period
  double estimated_seconds_max = 0.0;  ///< if every period needed max_plant_substeps
};

/// The budget of the assembly's traced run (its controller's trace columns, or the open-loop
/// profile's); the run time is measured on the assembly's own simulator. Throws
/// std::invalid_argument only for gains the controller rejects.
[[nodiscard]] ScenarioBudget scenario_budget(const sim::Assembly& assembly);

/// Throws io::InputError (file:line:column of the key, the key and what to change) if the run
/// does not fit; `where` is where the scenario's keys were written (io::load_scenario).
void require_budget(const ScenarioBudget& budget, const KeyPositions& where);

/// Lines for `check` and `simulate`: rows, bytes in memory and on disk, estimated run time; a
/// refusal names the key and, given `where`, its file:line:column.
[[nodiscard]] std::string describe_budget(const ScenarioBudget& budget,
                                          const KeyPositions* where = nullptr);

}  // namespace hydrosteer::io
