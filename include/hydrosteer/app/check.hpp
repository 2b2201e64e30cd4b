#pragma once
/// \file
/// The `hydrosteer check` pipeline: the feasibility of a reference for the plant before any
/// run, i.e. the plant's capability (model::assess_plant) and the reference's demand
/// (analysis::assess), the same assessment `simulate` warns with (analysis/preflight.hpp), and,
/// for a scenario the user named, the run's budget.

#include <optional>
#include <string>
#include <vector>

#include "hydrosteer/analysis/feasibility.hpp"
#include "hydrosteer/analysis/preflight.hpp"
#include "hydrosteer/app/exit_code.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"

namespace hydrosteer::app {

struct CheckRequest {
  /// A file, "-" or a built-in name. Empty: the built-in paper rig ("nominal") with the
  /// paper's printed reference (analysis::kPaperPrintedReference) unless an override sets one.
  std::string config;
  std::vector<io::ScenarioOverride> overrides;  ///< `--set`
};

struct CheckResult {
  ExitCode code = ExitCode::kOk;  ///< kOk feasible, kRunFailed infeasible
  std::string what;               ///< what was checked, for the title
  double horizon_s = 0.0;         ///< the scenario's duration: the reference's demand over it
  analysis::FeasibilityReport report;
  /// The traced run's budget, when the user named a scenario or an override.
  std::optional<analysis::ScenarioBudget> budget;
  io::KeyPositions positions;  ///< where the scenario's keys were written
};

/// Throws io::InputError for a scenario the loader or the assembly rejects.
[[nodiscard]] CheckResult check(const CheckRequest& request);

/// The report `check` prints: capability, demand, findings, conclusion, budget.
[[nodiscard]] std::string check_text(const CheckResult& result);

}  // namespace hydrosteer::app
