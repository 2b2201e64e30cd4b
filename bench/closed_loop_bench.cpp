/// The closed loop: the paper's nominal 6 s run at 1 kHz (sensors, controller, D/A, plant,
/// metrics observer), tracing off. Counters:
///   x_realtime    simulated seconds per wall-clock second (>= 3000 is the target)
///   allocs/run    heap allocations inside Simulator::run (0: the run is allocation-free)
///   step_dev_um   max |x - x_CVODE| along the run's own commands: the plant step's
///                 integration error, um (<= 1 is the target; see reference_deviation.hpp)
///   loop_dev_um   max |x - x_CVODE| between the fast and the CVODE closed loops: the loop's
///                 sensitivity (large for the sliding-mode law, whatever the step)
///   rms_err_mm    the run's tracking RMSE, so a broken loop cannot look fast

#include <benchmark/benchmark.h>

#include <map>
#include <string>
#include <typeinfo>

#include "hydrosteer/control/abc.hpp"
#include "hydrosteer/control/absmc_do.hpp"
#include "hydrosteer/control/pid.hpp"
#include "hydrosteer/control/proportional.hpp"
#include "support/allocation_meter.hpp"
#include "support/nominal.hpp"
#include "support/reference_deviation.hpp"
#include "support/tracking_error.hpp"

namespace hydrosteer::bench {
namespace {

template <class MakeController>
void closed_loop(benchmark::State& state, MakeController make_controller, NominalOptions options) {
  sim::Simulator simulator = make_nominal_simulator(options);
  auto controller = make_controller();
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
  state.counters["x_realtime"] = benchmark::Counter(
      options.duration_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["allocs/run"] = benchmark::Counter(static_cast<double>(allocations),
                                                    benchmark::Counter::kAvgIterations);
  state.counters["rms_err_mm"] = 1e3 * metrics.rms_error_m();
  // The CVODE comparison takes ~1 s; compute it once per configuration, not per repetition.
  static std::map<std::string, ReferenceDeviation> cache;
  const std::string key = std::string(typeid(controller).name()) + "/" +
                          std::to_string(options.plant_substeps) + "/" +
                          std::to_string(static_cast<int>(options.valve)) + "/" +
                          std::to_string(static_cast<int>(options.random_force));
  if (!cache.contains(key)) cache[key] = deviation_from_cvode(options, make_controller);
  const ReferenceDeviation deviation = cache[key];
  state.counters["step_dev_um"] = 1e6 * deviation.plant_step_m;
  state.counters["loop_dev_um"] = 1e6 * deviation.loop_m;
}

NominalOptions options_from(const benchmark::State& state) {
  NominalOptions options;
  options.plant_substeps = static_cast<int>(state.range(0));
  options.valve = state.range(1) != 0 ? model::ValveDynamics::kSecondOrder
                                      : model::ValveDynamics::kStatic;
  options.random_force = state.range(2) != 0;
  return options;
}

/// Argument grid: the library's default step and the coarsest step that still meets 1 um,
/// each valve model, with and without the paper's random force.
void closed_loop_arguments(benchmark::internal::Benchmark* b) {
  b->ArgNames({"substeps", "valve2", "force"});
  for (const int substeps : {1, sim::SimulationSettings{}.plant_substeps}) {
    for (const int valve2 : {0, 1}) {
      for (const int force : {0, 1}) b->Args({substeps, valve2, force});
    }
  }
  b->Unit(benchmark::kMillisecond);
}

void BM_ClosedLoop_AbsmcDo(benchmark::State& state) {
  closed_loop(
      state,
      [] { return nominal_controller<control::AbsmcDo>(control::AbsmcDoGains{}); },
      options_from(state));
}
BENCHMARK(BM_ClosedLoop_AbsmcDo)->Apply(closed_loop_arguments);

void BM_ClosedLoop_Abc(benchmark::State& state) {
  closed_loop(
      state, [] { return nominal_controller<control::Abc>(control::AbcGains{}); },
      options_from(state));
}
BENCHMARK(BM_ClosedLoop_Abc)->Args({1, 0, 0})->Unit(benchmark::kMillisecond);

void BM_ClosedLoop_Pid(benchmark::State& state) {
  closed_loop(
      state, [] { return nominal_controller<control::Pid>(control::PidGains{}); },
      options_from(state));
}
BENCHMARK(BM_ClosedLoop_Pid)->Args({1, 0, 0})->Unit(benchmark::kMillisecond);

void BM_ClosedLoop_Proportional(benchmark::State& state) {
  closed_loop(
      state, [] { return nominal_controller<control::Proportional>(control::ProportionalGains{}); },
      options_from(state));
}
BENCHMARK(BM_ClosedLoop_Proportional)->Args({1, 0, 0})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hydrosteer::bench
