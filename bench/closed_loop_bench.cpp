/// The closed loop: the paper's nominal 6 s run at 1 kHz (sensors, controller, D/A, plant,
/// metrics observer), tracing off. The real-time factor is simulated seconds per wall second.

#include <benchmark/benchmark.h>

#include "hydrosteer/control/proportional.hpp"
#include "support/allocation_meter.hpp"
#include "support/nominal.hpp"
#include "support/tracking_error.hpp"

namespace hydrosteer::bench {
namespace {

template <class Controller>
void closed_loop(benchmark::State& state, Controller controller, NominalOptions options) {
  sim::Simulator simulator = make_nominal_simulator(options);
  TrackingErrorObserver metrics;
  std::size_t allocations = 0;
  for (auto _ : state) {
    metrics = {};
    const AllocationMeter meter;
    const sim::RunResult result = simulator.run(controller, metrics);
    allocations += meter.allocations();
    if (!result.ok()) state.SkipWithError(sim::to_string(result.status));
    benchmark::DoNotOptimize(metrics);
  }
  const double simulated_s = options.duration_s;
  state.counters["x_realtime"] = benchmark::Counter(
      simulated_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["allocs/run"] = benchmark::Counter(static_cast<double>(allocations),
                                                    benchmark::Counter::kAvgIterations);
  state.counters["peak_err_mm"] = 1e3 * metrics.peak_abs_error_m;
  state.counters["rms_err_mm"] = 1e3 * metrics.rms_error_m();
  state.counters["substeps"] = options.plant_substeps;
}

void BM_ClosedLoop_Proportional(benchmark::State& state) {
  NominalOptions options;
  options.plant_substeps = static_cast<int>(state.range(0));
  options.random_force = state.range(1) != 0;
  closed_loop(state, control::Proportional{}, options);
}
BENCHMARK(BM_ClosedLoop_Proportional)
    ->ArgNames({"substeps", "random_force"})
    ->Args({sim::SimulationSettings{}.plant_substeps, 0})
    ->Args({sim::SimulationSettings{}.plant_substeps, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hydrosteer::bench
