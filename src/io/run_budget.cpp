#include "hydrosteer/io/run_budget.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include <fmt/format.h>

#include "hydrosteer/control/any_controller.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/model/plant.hpp"

namespace hydrosteer::io {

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

std::string describe_seconds(double s) {
  if (s < 1.0) return fmt::format("{:.2g} s", s);
  if (s < 120.0) return fmt::format("{:.3g} s", s);
  if (s < 7200.0) return fmt::format("{:.3g} min", s / 60.0);
  return fmt::format("{:.3g} h", s / 3600.0);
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

void require_budget(const ScenarioBudget& budget, const KeyPositions& where) {
  if (budget.run.fits()) return;
  const auto& e = budget.run.errors.front();
  throw InputError(where.locate(e.key), e.key, e.message);
}

std::string describe_budget(const ScenarioBudget& b, const KeyPositions* where) {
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

}  // namespace hydrosteer::io
