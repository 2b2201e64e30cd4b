#pragma once
/// \file
/// What is known about a scenario's run before it starts: its budget (the traced run's rows
/// and bytes, sim::run_budget, against this machine's memory budget, and a rough run time
/// measured on this machine) and, for a closed-loop run, the feasibility of its reference for
/// its plant (analysis::assess, the one implementation `check` prints). `simulate` refuses a
/// run whose budget does not fit and warns, then runs, when the reference is infeasible
/// (app/preflight.hpp); summary.json records both. docs/cli.md, "Guarantees", states the policy.

#include <functional>

#include "hydrosteer/analysis/feasibility.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/run_budget.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::analysis {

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

/// The feasibility of the assembly's reference and disturbance for the scenario's (true) plant
/// over its duration: what `check` prints.
[[nodiscard]] FeasibilityReport assess_scenario(const sim::Assembly& assembly);

struct Preflight {
  ScenarioBudget budget;
  bool assessed = false;  ///< false for an open-loop run (no reference to follow)
  FeasibilityReport feasibility{};
};

/// Called with the budget once it is known, before the feasibility is assessed (`simulate`
/// refuses a budget there, or starts the run on another thread while the scan goes on).
using BudgetKnown = std::function<void(const ScenarioBudget&)>;

/// Checks an assembly (the one the run then uses: `simulate` builds it once). Throws
/// std::invalid_argument only for gains the controller rejects, and what `budget_known` throws.
[[nodiscard]] Preflight preflight(const sim::Assembly& assembly,
                                  const BudgetKnown& budget_known = {});

/// Builds the scenario's assembly (`inputs`: the CSV samples the loader read) and checks it.
/// Throws std::invalid_argument for a scenario the assembly rejects.
[[nodiscard]] Preflight preflight(const sim::Scenario& scenario,
                                  const sim::LoadedInputs& inputs = {});

}  // namespace hydrosteer::analysis
