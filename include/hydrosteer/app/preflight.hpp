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

/// analysis::preflight; a scenario the assembly rejects is an io::InputError
/// (assembly_refusal: at the key `where` knows, else in the scenario's name).
[[nodiscard]] analysis::Preflight preflight(const sim::Scenario& scenario,
                                            const sim::LoadedInputs& inputs = {},
                                            const io::KeyPositions* where = nullptr);

/// The io::InputError for settings the assembly refuses (std::invalid_argument `what`): a
/// controller's constructor refusing its design plant or its gains is placed at the table the
/// user wrote, [controller.design_plant] when the scenario states one, else [controller]
/// (saying the design plant is then [plant]), with its file:line:column from `where` (the
/// file, or the built-in scenario's name, without it). Other refusals name the file alone.
[[nodiscard]] io::InputError assembly_refusal(const sim::Scenario& scenario,
                                              const io::KeyPositions& where,
                                              std::string_view what);

/// The same for an assembly already built (app::experiment, which places its refusals with
/// assembly_refusal).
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
