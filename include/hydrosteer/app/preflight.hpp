#pragma once
/// \file
/// The preflight of a pipeline's run (analysis/preflight.hpp: budget and feasibility) with the
/// pipeline's policy: a budget that does not fit is refused with the key's file:line:column,
/// an infeasible reference is warned about (the run goes on), and the texts `simulate` and
/// `check` show.

#include <string>

#include "hydrosteer/analysis/preflight.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::app {

/// analysis::preflight; a scenario the assembly rejects is an io::InputError naming it.
[[nodiscard]] analysis::Preflight preflight(const sim::Scenario& scenario,
                                            const sim::LoadedInputs& inputs = {});
/// The same for an assembly already built (app::experiment): gains it rejects are an
/// io::InputError naming the scenario.
[[nodiscard]] analysis::Preflight preflight(const sim::Assembly& assembly,
                                            const analysis::BudgetKnown& budget_known = {});

/// Throws io::InputError (file:line:column of the key, the key and what to change) if the run
/// does not fit; `where` is where the scenario's keys were written (io::load_scenario).
void require_budget(const analysis::ScenarioBudget& budget, const io::KeyPositions& where);

/// Lines for `check` and `simulate`: rows, bytes in memory and on disk, estimated run time; a
/// refusal names the key and, given `where`, its file:line:column.
[[nodiscard]] std::string describe_budget(const analysis::ScenarioBudget& budget,
                                          const io::KeyPositions* where = nullptr);

/// The warning `simulate` prints (stderr) for an infeasible reference, with the failed
/// findings; empty if the reference is feasible or was not assessed.
[[nodiscard]] std::string feasibility_warning(const analysis::Preflight& preflight);

}  // namespace hydrosteer::app
