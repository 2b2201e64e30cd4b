#include "hydrosteer/io/preflight.hpp"

#include <fmt/format.h>

#include "hydrosteer/io/scenario_runner.hpp"

namespace hydrosteer::io {

analysis::FeasibilityReport assess_scenario(const sim::Scenario& scenario) {
  const double horizon = scenario.simulation.duration_s;
  return analysis::assess(scenario.plant, build_reference(scenario.reference, horizon),
                          build_disturbance(scenario.disturbance, horizon), horizon);
}

Preflight preflight(const sim::Scenario& scenario) {
  Preflight p;
  p.budget = scenario_budget(scenario);
  if (!scenario.open_loop && p.budget.run.fits()) {
    p.feasibility = assess_scenario(scenario);
    p.assessed = true;
  }
  return p;
}

std::string feasibility_warning(const Preflight& p) {
  if (!p.assessed || p.feasibility.feasible) return {};
  std::string text =
      "warning: the reference is INFEASIBLE for this plant (the finding of `hydrosteer check`); "
      "running anyway: the tracking error will be set by the valve, not by the controller\n";
  for (const auto& line : p.feasibility.findings) {
    if (line.rfind("FAIL", 0) == 0) text += "warning:   " + line + "\n";
  }
  return text;
}

}  // namespace hydrosteer::io
