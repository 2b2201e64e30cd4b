#include "hydrosteer/app/preflight.hpp"

#include <stdexcept>
#include <string_view>
#include <variant>

#include <fmt/format.h>

namespace hydrosteer::app {

namespace {

std::string describe_seconds(double s) {
  if (s < 1.0) return fmt::format("{:.2g} s", s);
  if (s < 120.0) return fmt::format("{:.3g} s", s);
  if (s < 7200.0) return fmt::format("{:.3g} min", s / 60.0);
  return fmt::format("{:.3g} h", s / 3600.0);
}

}  // namespace

analysis::Preflight preflight(const sim::Scenario& scenario, const sim::LoadedInputs& inputs,
                              const io::KeyPositions* where) {
  try {
    return analysis::preflight(scenario, inputs);
  } catch (const std::invalid_argument& e) {  // settings the assembly rejects
    throw assembly_refusal(scenario, where != nullptr ? *where : io::KeyPositions(scenario.name),
                           e.what());
  }
}

io::InputError assembly_refusal(const sim::Scenario& scenario, const io::KeyPositions& where,
                                std::string_view what) {
  const std::string_view type = std::visit(
      [](const auto& gains) { return std::string_view(gains.kTypeName); }, scenario.controller);
  const bool by_controller = !scenario.open_loop && what.starts_with(type) &&
                             what.substr(type.size()).starts_with(":");
  if (!by_controller) {
    return io::InputError(where.locate(""), "", std::string(what));
  }
  if (scenario.design_plant.has_value()) {
    return io::InputError(where.locate("controller.design_plant"), "controller.design_plant",
                          std::string(what));
  }
  return io::InputError(
      where.locate("controller"), "controller",
      fmt::format("{} (the controller is designed on [plant]: the scenario states no "
                  "[controller.design_plant])",
                  what));
}

analysis::Preflight preflight(const sim::Assembly& assembly,
                              const analysis::BudgetKnown& budget_known) {
  try {
    return analysis::preflight(assembly, budget_known);
  } catch (const std::invalid_argument& e) {
    throw io::InputError({assembly.scenario().name}, "", e.what());
  }
}

void require_budget(const analysis::ScenarioBudget& budget, const io::KeyPositions& where) {
  if (budget.run.fits()) return;
  const auto& e = budget.run.errors.front();
  throw io::InputError(where.locate(e.key), e.key, e.message);
}

std::string describe_budget(const analysis::ScenarioBudget& b, const io::KeyPositions* where) {
  const auto& r = b.run;
  if (!r.fits()) {
    const auto& e = r.errors.front();
    return where != nullptr
               ? fmt::format("  REFUSED by simulate: {}: {}: {}\n",
                             where->locate(e.key).describe(), e.key, e.message)
               : fmt::format("  REFUSED by simulate: {}: {}\n", e.key, e.message);
  }
  return fmt::format(
      "  trace                                        {:.0f} rows x {} columns\n"
      "  trace in memory (budget {})           {:>10}\n"
      "  trace.csv (at most) + trace.mat on disk      {:>10} + {}\n"
      "  plant sub-steps                              {:.4g}{}\n"
      "  estimated run time on this machine           {:>10}{}\n",
      r.trace_rows, r.trace_columns, sim::describe_bytes(r.max_trace_bytes),
      sim::describe_bytes(r.trace_bytes), sim::describe_bytes(r.csv_bytes_max),
      sim::describe_bytes(r.mat_bytes), r.plant_substeps_min,
      r.plant_substeps_max > r.plant_substeps_min
          ? fmt::format(" (up to {:.4g} if every period needs max_plant_substeps)",
                        r.plant_substeps_max)
          : std::string(),
      describe_seconds(b.estimated_seconds),
      b.estimated_seconds_max > b.estimated_seconds
          ? fmt::format(" (up to {})", describe_seconds(b.estimated_seconds_max))
          : std::string());
}

std::string feasibility_warning(const analysis::Preflight& p) {
  if (!p.assessed || p.feasibility.feasible) return {};
  std::string text =
      p.feasibility.integration_stable
          ? "warning: the reference is INFEASIBLE for this plant (the finding of `hydrosteer "
            "check`); running anyway: the tracking error will be set by the valve, not by the "
            "controller\n"
          : "warning: the plant step is too long for the plant's stiffest mode (the finding of "
            "`hydrosteer check`); running anyway: RK4 will diverge\n";
  for (const auto& line : p.feasibility.findings) {
    if (line.rfind("FAIL", 0) == 0) text += "warning:   " + line + "\n";
  }
  return text;
}

}  // namespace hydrosteer::app
