#pragma once
/// \file
/// What is known about a scenario's run before it starts: its budget (rows, bytes, estimated
/// time: run_budget.hpp) and, for a closed-loop run, the feasibility of its reference for its
/// plant (analysis::assess, the one implementation `check` prints). `simulate` refuses a run
/// whose budget does not fit and warns, then runs, when the reference is infeasible.

#include <string>

#include "hydrosteer/analysis/feasibility.hpp"
#include "hydrosteer/io/run_budget.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::io {

/// The feasibility of the assembly's reference and disturbance for the scenario's (true) plant
/// over its duration: what `check` prints.
[[nodiscard]] analysis::FeasibilityReport assess_scenario(const sim::Assembly& assembly);

struct Preflight {
  ScenarioBudget budget;
  bool assessed = false;  ///< false for an open-loop run (no reference to follow)
  analysis::FeasibilityReport feasibility{};
};

/// Builds the scenario's assembly (`inputs`: the CSV samples the loader read) and checks it.
/// Throws io::InputError for a scenario the assembly rejects.
[[nodiscard]] Preflight preflight(const sim::Scenario& scenario,
                                  const sim::LoadedInputs& inputs = {});

/// The warning `simulate` prints (stderr) for an infeasible reference, with the failed
/// findings; empty if the reference is feasible or was not assessed.
[[nodiscard]] std::string feasibility_warning(const Preflight& preflight);

}  // namespace hydrosteer::io
