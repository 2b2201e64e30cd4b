/// Many runs: Monte-Carlo batches of the nominal closed loop (ABSMC-DO, library default plant
/// step) through analysis::run_batch.
/// Each run draws +-10 % mass, +-10 % bulk modulus, and its sensor-noise seed from its own
/// generator (run_seed(batch seed, index)); the paper's random force (4.2.3) is on, with a seed
/// of its own, in every other run.
///
///   BM_Batch/runs:N/threads:T      wall time of one batch of N runs on T threads
///   BM_BatchParallelEfficiency     serial and 2-thread batches of the same runs, timed
///                                  back-to-back in one benchmark, so the efficiency
///                                  t_serial / (2 t_parallel) is a ratio measured in one run;
///                                  `identical` is 1 if every result matched bit for bit;
///                                  work_eff = serial CPU / parallel CPU (process CPU time,
///                                  TBB workers included) and cores_got = parallel CPU / wall
///                                  separate our overhead from the machine's other load.

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstring>
#include <random>

#include "hydrosteer/analysis/batch.hpp"
#include "hydrosteer/control/absmc_do.hpp"
#include "support/cpu_clock.hpp"
#include "support/nominal.hpp"
#include "support/tracking_error.hpp"

namespace hydrosteer::bench {
namespace {

NominalOptions draw_run(std::size_t index, analysis::SplitMix64& rng) {
  std::uniform_real_distribution<double> scale(0.9, 1.1);
  NominalOptions options;
  options.mass_scale = scale(rng);
  options.bulk_modulus_scale = scale(rng);
  options.sensor_seed = rng();
  options.force_seed = rng();
  options.random_force = index % 2 == 1;
  return options;
}

struct RunSummary {
  double peak_abs_error_m = 0.0;
  double rms_error_m = 0.0;
  double final_position_m = 0.0;
  bool ok = false;
};

RunSummary run_one(const NominalOptions& options) {
  // ABSMC-DO designed for the nominal plant, whatever this run's plant is (paper 4.2.2).
  const sim::Assembly assembly = nominal_assembly(options);
  sim::Simulator simulator = assembly.simulator();
  auto controller = std::get<control::AbsmcDo>(assembly.controller(control::AbsmcDoGains{}));
  TrackingErrorObserver metrics;
  const sim::RunResult result = simulator.run(controller, metrics);
  return {metrics.peak_abs_error_m, metrics.rms_error_m(), result.final_state.position(),
          result.ok()};
}

/// The configure phase of one batch run: scenario, plant, reference and force tables, sensors,
/// controller (the multi-sine and random-force peak scans dominate).
void BM_RunSetup(benchmark::State& state) {
  analysis::SplitMix64 rng(1);
  for (auto _ : state) {
    NominalOptions options = draw_run(1, rng);
    const sim::Assembly assembly = nominal_assembly(options);
    sim::Simulator simulator = assembly.simulator();
    auto controller = std::get<control::AbsmcDo>(assembly.controller(control::AbsmcDoGains{}));
    benchmark::DoNotOptimize(&simulator);
    benchmark::DoNotOptimize(&controller);
  }
}
BENCHMARK(BM_RunSetup)->Unit(benchmark::kMicrosecond);

std::vector<RunSummary> batch(std::size_t runs, int threads) {
  return analysis::run_batch(runs, 2021, draw_run, run_one, {.threads = threads});
}

void BM_Batch(benchmark::State& state) {
  const auto runs = static_cast<std::size_t>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  double elapsed_s = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    auto results = batch(runs, threads);
    elapsed_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    benchmark::DoNotOptimize(results.data());
  }
  const double total_runs = static_cast<double>(runs) * static_cast<double>(state.iterations());
  state.counters["runs/s"] = total_runs / elapsed_s;
  state.counters["ms/run"] = 1e3 * elapsed_s / total_runs;
}
BENCHMARK(BM_Batch)
    ->ArgNames({"runs", "threads"})
    ->Args({1, 1})
    ->Args({10, 1})
    ->Args({10, 2})
    ->Args({100, 1})
    ->Args({100, 2})
    ->Args({1000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

bool identical(const std::vector<RunSummary>& a, const std::vector<RunSummary>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].ok != b[i].ok ||
        std::memcmp(&a[i].peak_abs_error_m, &b[i].peak_abs_error_m, 3 * sizeof(double)) != 0) {
      return false;
    }
  }
  return true;
}

void BM_BatchParallelEfficiency(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  const auto runs = static_cast<std::size_t>(state.range(0));
  double serial_s = 0.0;
  double parallel_s = 0.0;
  double serial_cpu_s = 0.0;
  double parallel_cpu_s = 0.0;
  bool all_identical = true;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const double c0 = process_cpu_s();
    const auto serial = batch(runs, 1);
    const auto t1 = Clock::now();
    const double c1 = process_cpu_s();
    const auto parallel = batch(runs, 2);
    const auto t2 = Clock::now();
    const double c2 = process_cpu_s();
    serial_s += std::chrono::duration<double>(t1 - t0).count();
    parallel_s += std::chrono::duration<double>(t2 - t1).count();
    serial_cpu_s += c1 - c0;
    parallel_cpu_s += c2 - c1;
    all_identical = all_identical && identical(serial, parallel);
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["serial_s"] = serial_s / n;
  state.counters["parallel_s"] = parallel_s / n;
  state.counters["speedup"] = serial_s / parallel_s;
  state.counters["efficiency"] = serial_s / (2.0 * parallel_s);
  state.counters["identical"] = all_identical ? 1.0 : 0.0;
  // Load-independent view: CPU work of the parallel batch against the serial one (1 = no
  // parallel overhead), and how many cores the parallel batch actually got (2 on an idle
  // machine; less when other processes hold the cores).
  state.counters["work_eff"] = serial_cpu_s / parallel_cpu_s;
  state.counters["cores_got"] = parallel_cpu_s / parallel_s;
  state.counters["serial_cores"] = serial_cpu_s / serial_s;  // 1 on an idle machine
}
BENCHMARK(BM_BatchParallelEfficiency)
    ->ArgName("runs")
    ->Arg(1000)
    ->Iterations(1)
    ->Repetitions(3)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
}  // namespace hydrosteer::bench
