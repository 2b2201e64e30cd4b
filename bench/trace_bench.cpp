/// Tracing (all timings are CPU time of the benchmark thread): the cost of recording every control instant (sim::TraceRecorder, to memory), stated
/// apart from the run, and the memory a traced run needs against its length.
///
///   BM_TraceCost          the nominal run untraced (metrics only) and traced (metrics + full
///                         trace), alternated inside one benchmark, so the difference is
///                         measured under the same machine load: trace_ns/tick is the cost
///                         of writing one row
///   BM_TraceWrite/format  writing the recorded 6 s trace (6001 rows) to a file in /tmp:
///                         CSV (shortest round-trip text) and MAT v5 (binary), separately
///   BM_RunMemory_Traced   the trace is allocated once, before the run (rows x columns x 8 B);
///                         the run itself allocates nothing (run_allocs = 0) whatever its length

#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <unistd.h>

#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/io/trace_writers.hpp"
#include "hydrosteer/sim/trace.hpp"
#include "support/allocation_meter.hpp"
#include "support/cpu_clock.hpp"
#include "support/nominal.hpp"
#include "support/tracking_error.hpp"

namespace hydrosteer::bench {
namespace {

/// Metrics and trace from one run (what `hydrosteer simulate` does).
struct MetricsAndTrace {
  TrackingErrorObserver* metrics;
  sim::TraceRecorder* trace;
  void on_tick(const sim::TickRecord& record, std::span<const double> signals) noexcept {
    metrics->on_tick(record, signals);
    trace->on_tick(record, signals);
  }
};

void BM_TraceCost(benchmark::State& state) {
  sim::Simulator simulator = make_nominal_simulator({});
  auto controller = nominal_controller<control::Proportional>(control::ProportionalGains{});
  sim::TraceRecorder trace = sim::TraceRecorder::for_run<control::Proportional>(simulator);
  TrackingErrorObserver metrics;
  MetricsAndTrace both{&metrics, &trace};
  double untraced_s = 0.0;
  double traced_s = 0.0;
  std::size_t run_allocs = 0;
  for (auto _ : state) {
    const double t0 = thread_cpu_s();
    metrics = {};
    (void)simulator.run(controller, metrics);
    const double t1 = thread_cpu_s();
    metrics = {};
    trace.clear();
    const AllocationMeter meter;
    (void)simulator.run(controller, both);
    run_allocs += meter.allocations();
    const double t2 = thread_cpu_s();
    untraced_s += t1 - t0;
    traced_s += t2 - t1;
    benchmark::DoNotOptimize(trace.column(0).data());
  }
  const auto n = static_cast<double>(state.iterations());
  const auto rows = static_cast<double>(trace.rows());
  state.counters["untraced_ms"] = 1e3 * untraced_s / n;
  state.counters["traced_ms"] = 1e3 * traced_s / n;
  state.counters["trace_ns/tick"] = 1e9 * (traced_s - untraced_s) / (n * rows);
  state.counters["trace_share"] = (traced_s - untraced_s) / traced_s;
  state.counters["columns"] = static_cast<double>(trace.column_count());
  state.counters["run_allocs"] = static_cast<double>(run_allocs) / n;
}
BENCHMARK(BM_TraceCost)->Unit(benchmark::kMillisecond);

void BM_TraceWrite(benchmark::State& state) {
  const bool mat = state.range(0) != 0;
  sim::Simulator simulator = make_nominal_simulator({});
  auto controller = nominal_controller<control::Proportional>(control::ProportionalGains{});
  sim::TraceRecorder trace = sim::TraceRecorder::for_run<control::Proportional>(simulator);
  (void)simulator.run(controller, trace);
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      ("hydrosteer_bench_trace_" + std::to_string(::getpid()) + (mat ? ".mat" : ".csv"));
  double elapsed_s = 0.0;
  for (auto _ : state) {
    const double start_s = thread_cpu_s();
    if (mat) {
      io::write_trace_mat(file, trace);
    } else {
      io::write_trace_csv(file, trace);
    }
    elapsed_s += thread_cpu_s() - start_s;
  }
  const auto bytes = static_cast<double>(std::filesystem::file_size(file));
  std::filesystem::remove(file);
  state.counters["file_MB"] = bytes / 1.0e6;
  state.counters["ns/row"] = 1e9 * elapsed_s /
                            (static_cast<double>(trace.rows()) * static_cast<double>(state.iterations()));
}
BENCHMARK(BM_TraceWrite)->ArgName("mat")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_RunMemory_Traced(benchmark::State& state) {
  NominalOptions options;
  options.duration_s = static_cast<double>(state.range(0));
  std::size_t setup_peak = 0;
  std::size_t trace_bytes = 0;
  std::size_t run_allocs = 0;
  std::size_t run_peak = 0;
  for (auto _ : state) {
    state.PauseTiming();
    std::optional<sim::Simulator> simulator;
    std::optional<control::Proportional> controller;
    std::optional<sim::TraceRecorder> trace;
    {
      const AllocationMeter meter;
      simulator.emplace(make_nominal_simulator(options));
      controller.emplace(nominal_controller<control::Proportional>(control::ProportionalGains{}));
      setup_peak = meter.peak_live_bytes();
      const AllocationMeter trace_meter;
      trace.emplace(sim::TraceRecorder::for_run<control::Proportional>(*simulator));
      trace_bytes = trace_meter.peak_live_bytes();
    }
    state.ResumeTiming();
    const AllocationMeter meter;
    const sim::RunResult result = simulator->run(*controller, *trace);
    run_allocs = std::max(run_allocs, meter.allocations());
    run_peak = std::max(run_peak, meter.peak_live_bytes());
    if (static_cast<std::int64_t>(trace->rows()) != result.ticks_recorded) {
      state.SkipWithError("trace rows differ from the ticks recorded");
    }
  }
  state.counters["setup_peak_B"] = static_cast<double>(setup_peak);
  state.counters["trace_B"] = static_cast<double>(trace_bytes);
  state.counters["run_allocs"] = static_cast<double>(run_allocs);
  state.counters["run_peak_B"] = static_cast<double>(run_peak);
}
BENCHMARK(BM_RunMemory_Traced)
    ->ArgName("duration_s")
    ->Arg(1)
    ->Arg(6)
    ->Arg(10)
    ->Arg(60)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hydrosteer::bench
