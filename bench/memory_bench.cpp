/// Memory of one run against its length, tracing off. Counters (bytes are malloc'd block sizes):
///   setup_allocs, setup_peak_B   building the simulator and the controller (the configure phase)
///   run_allocs, run_peak_B       inside Simulator::run: both must be 0 for every duration, i.e.
///                                a run's memory does not grow with its length
///   ns/tick                      CPU time per control instant: flat in the duration

#include <benchmark/benchmark.h>

#include <algorithm>
#include <optional>

#include "hydrosteer/control/proportional.hpp"
#include "support/allocation_meter.hpp"
#include "support/cpu_clock.hpp"
#include "support/nominal.hpp"
#include "support/tracking_error.hpp"

namespace hydrosteer::bench {
namespace {

void BM_RunMemory_TracingOff(benchmark::State& state) {
  NominalOptions options;
  options.duration_s = static_cast<double>(state.range(0));
  // No random force: its 1.5-4.5 s window would make the cost per tick depend on the length.
  std::size_t setup_allocs = 0;
  std::size_t setup_peak = 0;
  std::size_t run_allocs = 0;
  std::size_t run_peak = 0;
  std::int64_t ticks = 0;
  double run_s = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    std::optional<sim::Simulator> simulator;
    std::optional<control::Proportional> controller;
    {
      const AllocationMeter meter;
      simulator.emplace(make_nominal_simulator(options));
      controller.emplace(nominal_controller<control::Proportional>(control::ProportionalGains{}));
      setup_allocs = meter.allocations();
      setup_peak = meter.peak_live_bytes();
    }
    TrackingErrorObserver metrics;
    state.ResumeTiming();
    const double start_s = thread_cpu_s();
    const AllocationMeter meter;
    const sim::RunResult result = simulator->run(*controller, metrics);
    run_s += thread_cpu_s() - start_s;
    run_allocs = std::max(run_allocs, meter.allocations());
    run_peak = std::max(run_peak, meter.peak_live_bytes());
    ticks = result.ticks_recorded;
    benchmark::DoNotOptimize(metrics);
  }
  state.counters["setup_allocs"] = static_cast<double>(setup_allocs);
  state.counters["setup_peak_B"] = static_cast<double>(setup_peak);
  state.counters["run_allocs"] = static_cast<double>(run_allocs);
  state.counters["run_peak_B"] = static_cast<double>(run_peak);
  state.counters["ns/tick"] =
      1e9 * run_s / (static_cast<double>(ticks) * static_cast<double>(state.iterations()));
}
BENCHMARK(BM_RunMemory_TracingOff)
    ->ArgName("duration_s")
    ->Arg(1)
    ->Arg(6)
    ->Arg(10)
    ->Arg(60)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hydrosteer::bench
