#pragma once
/// \file
/// What is known about a scenario's run before it starts: its budget (rows, bytes, estimated
/// time: run_budget.hpp) and, for a closed-loop run, the feasibility of its reference for its
/// plant (analysis::assess, the one implementation `check` prints). `simulate` refuses a run
/// whose budget does not fit and warns, then runs, when the reference is infeasible.

#include <string>

#include "hydrosteer/analysis/feasibility.hpp"
#include "hydrosteer/io/run_budget.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::io {

/// The feasibility of the scenario's reference and disturbance over its duration (what
/// `check --config` prints). Throws io::InputError if a CSV profile cannot be read.
[[nodiscard]] analysis::FeasibilityReport assess_scenario(const sim::Scenario& scenario);

struct Preflight {
  ScenarioBudget budget;
  bool assessed = false;  ///< false for an open-loop run (no reference to follow)
  analysis::FeasibilityReport feasibility{};
};

[[nodiscard]] Preflight preflight(const sim::Scenario& scenario);

/// The warning `simulate` prints (stderr) for an infeasible reference, with the failed
/// findings; empty if the reference is feasible or was not assessed.
[[nodiscard]] std::string feasibility_warning(const Preflight& preflight);

}  // namespace hydrosteer::io
