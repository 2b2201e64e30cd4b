// Real-time runtime benchmarks (issue 10): the bare clock_nanosleep probe and the runtime
// measured side by side in one run, and the lossless soak. Not part of `make bench`'s default
// filter-free run time budget: run it on its own (bench/README.md, "Real-time runtime"):
//
//   build/bin/hydrosteer_rt_bench --benchmark_filter=ProbeVsRuntime
//   HYDROSTEER_RT_SOAK_S=600 build/bin/hydrosteer_rt_bench --benchmark_filter=Soak
//
// ProbeVsRuntime alternates blocks (probe, runtime, probe, runtime, ...) so both see the same
// host over the same minutes; each side's samples are pooled into one histogram.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/control/absmc_do.hpp"
#include "hydrosteer/rt/probe.hpp"
#include "hydrosteer/rt/session.hpp"
#include "hydrosteer/rt/sim_backend.hpp"

namespace {

using namespace hydrosteer;

double env_seconds(const char* name, double fallback) {
  const char* text = std::getenv(name);
  return text == nullptr ? fallback : std::atof(text);
}

rt::RealtimeOptions options_from_env() {
  rt::RealtimeOptions o;
  o.fifo_priority = static_cast<int>(env_seconds("HYDROSTEER_RT_FIFO", 0));
  o.cpu = static_cast<int>(env_seconds("HYDROSTEER_RT_CPU", -1));
  o.lock_memory = env_seconds("HYDROSTEER_RT_MLOCK", 0) > 0;
  o.prefault_stack_bytes = 256 * 1024;
  return o;
}

struct RuntimeBlock {
  rt::SessionResult session;
  rt::LogContents log;
};

/// One runtime session of `seconds` on the sim backend with ABSMC-DO (the paper's controller).
RuntimeBlock run_runtime(double seconds, std::size_t ring_capacity = 1 << 16) {
  sim::Scenario scenario;
  scenario.simulation.duration_s = seconds;
  scenario.controller = control::AbsmcDoGains{};
  const sim::Assembly assembly(scenario);
  rt::SimBackend backend(assembly.simulator());
  const double period = scenario.simulation.control_period_s;
  auto controller = std::get<control::AbsmcDo>(assembly.controller());
  rt::SessionConfig config;
  config.loop = {period, static_cast<std::int64_t>(std::llround(seconds / period)),
                 rt::OverrunPolicy::kContinue};
  config.realtime = options_from_env();
  config.plant = {scenario.plant.cylinder.stroke_m, scenario.plant.fluid.supply_pressure_Pa,
                  {scenario.sensors.position.min_value, scenario.sensors.pressure1.min_value,
                   scenario.sensors.pressure2.min_value},
                  {scenario.sensors.position.max_value, scenario.sensors.pressure1.max_value,
                   scenario.sensors.pressure2.max_value}};
  config.ring_capacity = ring_capacity;
  config.log_file = std::filesystem::temp_directory_path() /
                    ("hydrosteer_rt_bench_" + std::to_string(::getpid()) + ".bin");
  config.header_json = "{}";
  rt::LoopControl control;
  RuntimeBlock block;
  block.session = rt::run_session(backend, controller, assembly.reference(), config, control);
  block.log = rt::read_log(config.log_file);
  std::filesystem::remove(config.log_file);
  return block;
}

void set_percentiles(benchmark::State& state, const std::string& prefix, const rt::Percentiles& p) {
  state.counters[prefix + "_p50_us"] = p.p50_us;
  state.counters[prefix + "_p99_us"] = p.p99_us;
  state.counters[prefix + "_p999_us"] = p.p999_us;
  state.counters[prefix + "_max_us"] = p.max_us;
}

void BM_ProbeVsRuntime(benchmark::State& state) {
  const double block_s = env_seconds("HYDROSTEER_RT_BLOCK_S", 5.0);
  const int blocks = static_cast<int>(env_seconds("HYDROSTEER_RT_BLOCKS", 4));
  constexpr double kPeriod = 1.0e-3;
  for (auto _ : state) {
    rt::LatencyHistogram probe_wakeup, probe_jitter, rt_wakeup, rt_jitter, rt_tet, rt_controller;
    std::int64_t overruns = 0, lost = 0;
    for (int b = 0; b < blocks; ++b) {
      // Probe block: the same schedule with nothing to do.
      {
        const auto ticks = static_cast<std::int64_t>(std::llround(block_s / kPeriod));
        const auto options = options_from_env();
        const auto period_ns = static_cast<std::int64_t>(kPeriod * 1e9);
        (void)rt::apply_realtime_options(options);
        const std::int64_t t0 = rt::monotonic_now_ns() + period_ns;
        std::int64_t previous = 0;
        for (std::int64_t k = 0; k < ticks; ++k) {
          const std::int64_t due = t0 + k * period_ns;
          rt::sleep_until_ns(due);
          const std::int64_t wake = rt::monotonic_now_ns();
          probe_wakeup.add(wake - due);
          if (k > 0) probe_jitter.add(std::llabs(wake - previous - period_ns));
          previous = wake;
        }
      }
      // Runtime block: the whole session (loop thread, writer thread, log file).
      const RuntimeBlock block = run_runtime(block_s);
      overruns += block.session.loop.overruns;
      lost += block.session.loop.records_lost;
      std::int64_t previous_wake = -1;
      for (const auto& r : block.log.records) {
        rt_wakeup.add(r.wake_ns - r.due_ns);
        rt_tet.add(r.end_ns - r.wake_ns);
        rt_controller.add(r.controller_ns);
        if (previous_wake >= 0) rt_jitter.add(std::llabs(r.wake_ns - previous_wake - 1'000'000));
        previous_wake = r.wake_ns;
      }
    }
    state.SetIterationTime(2.0 * block_s * blocks);
    set_percentiles(state, "probe_wake", probe_wakeup.percentiles());
    set_percentiles(state, "rt_wake", rt_wakeup.percentiles());
    set_percentiles(state, "probe_jitter", probe_jitter.percentiles());
    set_percentiles(state, "rt_jitter", rt_jitter.percentiles());
    set_percentiles(state, "rt_tet", rt_tet.percentiles());
    set_percentiles(state, "rt_ctrl_tet", rt_controller.percentiles());
    state.counters["rt_overruns"] = static_cast<double>(overruns);
    state.counters["rt_records_lost"] = static_cast<double>(lost);
    state.counters["ticks_per_side"] = static_cast<double>(probe_wakeup.count());
  }
}
BENCHMARK(BM_ProbeVsRuntime)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

void BM_Soak(benchmark::State& state) {
  const double seconds = env_seconds("HYDROSTEER_RT_SOAK_S", 20.0);
  for (auto _ : state) {
    const RuntimeBlock block = run_runtime(seconds);
    const auto& s = block.session;
    state.SetIterationTime(seconds);
    state.counters["ticks"] = static_cast<double>(s.loop.ticks_run);
    state.counters["records_in_file"] = static_cast<double>(block.log.records.size());
    state.counters["records_lost"] = static_cast<double>(s.loop.records_lost);
    state.counters["overruns"] = static_cast<double>(s.loop.overruns);
    set_percentiles(state, "wake", s.stats.wakeup_latency);
    set_percentiles(state, "tet", s.stats.tet);
    set_percentiles(state, "ctrl_tet", s.stats.controller_tet);
  }
}
BENCHMARK(BM_Soak)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
