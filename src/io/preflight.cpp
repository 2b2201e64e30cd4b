#include "hydrosteer/io/preflight.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"

namespace hydrosteer::io {

analysis::FeasibilityReport assess_scenario(const sim::Assembly& assembly) {
  const sim::Scenario& s = assembly.scenario();
  return analysis::assess(s.plant, assembly.reference(), assembly.disturbance(),
                          s.simulation.duration_s);
}

Preflight preflight(const sim::Scenario& scenario, const sim::LoadedInputs& inputs) {
  Preflight p;
  try {
    const sim::Assembly assembly(scenario, inputs);
    p.budget = scenario_budget(assembly);
    if (!scenario.open_loop && p.budget.run.fits()) {
      p.feasibility = assess_scenario(assembly);
      p.assessed = true;
    }
  } catch (const std::invalid_argument& e) {
    throw InputError({scenario.name}, "", e.what());  // settings the assembly rejects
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
