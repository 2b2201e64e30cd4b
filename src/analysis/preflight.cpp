#include "hydrosteer/analysis/preflight.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "hydrosteer/control/any_controller.hpp"
#include "hydrosteer/model/plant.hpp"

namespace hydrosteer::analysis {

namespace {

std::size_t controller_signal_count(const sim::Assembly& assembly) {
  if (assembly.scenario().open_loop) return sim::OpenLoopVoltage::kSignalNames.size();
  return control::signal_names(assembly.controller()).size();
}

/// Work timed for the estimate: up to 200 periods or 20000 plant sub-steps, enough to average
/// out the clock and short enough (a few ms) for `check`.
constexpr std::int64_t kTimedPeriods = 200;
constexpr std::int64_t kTimedSubsteps = 20000;

double measure_seconds_per_period(const sim::Assembly& assembly) {
  try {
    sim::Simulator simulator = assembly.simulator();
    const std::int64_t timed = std::clamp<std::int64_t>(
        kTimedSubsteps / std::max(1, assembly.scenario().simulation.plant_substeps), 1,
        std::max<std::int64_t>(1, std::min<std::int64_t>(kTimedPeriods, simulator.period_count())));
    sim::Stepper stepper(simulator);  // at rest, 0 V held
    const auto begin = std::chrono::steady_clock::now();
    for (std::int64_t k = 0; k < timed; ++k) {
      if (stepper.advance() != sim::RunStatus::kCompleted) break;
    }
    const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - begin;
    return elapsed.count() / static_cast<double>(timed);
  } catch (const std::exception&) {
    return 0.0;  // settings the simulator rejects: the budget's errors say why
  }
}

}  // namespace

double trace_memory_budget_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_size = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return kMaxTraceMemoryBytes;
  return std::min(kMaxTraceMemoryBytes,
                  0.5 * static_cast<double>(pages) * static_cast<double>(page_size));
}

ScenarioBudget scenario_budget(const sim::Assembly& assembly) {
  ScenarioBudget b;
  b.run = sim::run_budget(assembly.scenario().simulation, controller_signal_count(assembly),
                          trace_memory_budget_bytes());
  if (b.run.periods > 0.0 && b.run.periods <= sim::kMaxPeriodCount) {
    b.seconds_per_period = measure_seconds_per_period(assembly);
    b.estimated_seconds = b.run.periods * b.seconds_per_period;
    b.estimated_seconds_max =
        b.run.plant_substeps_min > 0.0
            ? b.estimated_seconds * b.run.plant_substeps_max / b.run.plant_substeps_min
            : b.estimated_seconds;
  }
  return b;
}

FeasibilityReport assess_scenario(const sim::Assembly& assembly) {
  const sim::Scenario& s = assembly.scenario();
  FeasibilityReport report =
      assess(s.plant, assembly.reference(), assembly.disturbance(), s.simulation.duration_s);
  assess_plant_step(report, s.simulation);
  return report;
}

Preflight preflight(const sim::Assembly& assembly, const BudgetKnown& budget_known) {
  Preflight p;
  p.budget = scenario_budget(assembly);
  if (budget_known) budget_known(p.budget);
  if (!assembly.scenario().open_loop && p.budget.run.fits()) {
    p.feasibility = assess_scenario(assembly);
    p.assessed = true;
  }
  return p;
}

Preflight preflight(const sim::Scenario& scenario, const sim::LoadedInputs& inputs) {
  return preflight(sim::Assembly(scenario, inputs));
}

}  // namespace hydrosteer::analysis
