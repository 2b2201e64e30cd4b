/// Campaigns (issue 12): many runs of the paper's nominal 6 s scenario (4.2.1: ABSMC-DO, rig
/// sensors, metrics only, no trace), each with its own plant parameters and noise seed, as
/// `hydrosteer campaign` runs them: per run, the varied scenario, sim::validate, its assembly,
/// a simulator and a controller, then the run into a MetricsObserver.
///
///   BM_CampaignSetup/reuse:R   the per-run configure phase; R = 0 builds each run's assembly
///                              from scratch, R = 1 from the campaign's base assembly
///                              (sim::Assembly(base, varied)), which reuses the reference,
///                              its r(t_k) table and the disturbance
///   BM_CampaignRun/table:T     one run's closed loop (the simulator and controller reused);
///                              T = 1 reads the reference from the assembly's table, T = 0
///                              evaluates it per tick
///   BM_CampaignRunInterleaved/runs:K   K runs stepped in lockstep on one core
///                              (analysis::run_lockstep); x_realtime is the aggregate
///   BM_CampaignBatch/runs:N/threads:T/interleave:K   N campaign runs through
///                              analysis::run_batch on T threads, setup included (wall)

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <random>
#include <stdexcept>
#include <vector>

#include "hydrosteer/analysis/batch.hpp"
#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/interleaved.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/closed_loop.hpp"

namespace hydrosteer::bench {
namespace {

constexpr std::uint64_t kCampaignSeed = 2021;

/// The campaign's base: the paper's nominal run, controllers designed on the nominal plant.
sim::Scenario base_scenario() {
  sim::Scenario s = analysis::paper_scenario(analysis::PaperExperiment::kNoDisturbance);
  s.design_plant = s.plant;
  return s;
}

const analysis::Experiment& base_experiment() {
  static const analysis::Experiment base = analysis::make_experiment(base_scenario());
  return base;
}

/// Run i's scenario: +-20 % mass and bulk modulus, its own noise seed (what a robustness
/// campaign samples).
sim::Scenario vary(std::size_t /*index*/, analysis::SplitMix64& rng) {
  std::uniform_real_distribution<double> scale(0.8, 1.2);
  sim::Scenario s = base_experiment().scenario();
  s.plant.load.mass_kg *= scale(rng);
  s.plant.fluid.bulk_modulus_Pa *= scale(rng);
  s.sensors.seed = rng();
  return s;
}

void require_valid(const sim::Scenario& s) {
  if (!sim::validate(s).empty()) throw std::logic_error("campaign bench: invalid scenario");
}

void BM_CampaignSetup(benchmark::State& state) {
  const bool reuse = state.range(0) != 0;
  const analysis::Experiment& base = base_experiment();
  std::size_t index = 0;
  for (auto _ : state) {
    analysis::SplitMix64 rng(analysis::run_seed(kCampaignSeed, index++));
    sim::Scenario varied = vary(index, rng);
    require_valid(varied);
    const analysis::Experiment experiment = reuse ? sim::Assembly(base, std::move(varied))
                                                  : analysis::make_experiment(varied);
    sim::Simulator simulator = experiment.simulator();
    control::AnyController controller = experiment.controller();
    benchmark::DoNotOptimize(&simulator);
    benchmark::DoNotOptimize(&controller);
  }
}
BENCHMARK(BM_CampaignSetup)->ArgName("reuse")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_CampaignRun(benchmark::State& state) {
  analysis::SplitMix64 rng(analysis::run_seed(kCampaignSeed, 0));
  const sim::Assembly experiment(base_experiment(), vary(0, rng));
  const sim::Scenario& s = experiment.scenario();
  // table:0 evaluates the multi-sine at every tick, as before sim::TabulatedReference
  // (the same numbers: tests/analysis/assembly_reuse_test.cpp).
  sim::Simulator simulator =
      state.range(0) != 0
          ? experiment.simulator()
          : sim::Simulator(model::Plant(s.plant), experiment.reference(), experiment.disturbance(),
                           s.sensors, s.actuator, s.simulation);
  control::AnyController controller = experiment.controller();
  analysis::MetricsObserver metrics;
  for (auto _ : state) {
    metrics.reset();
    const sim::RunResult result = sim::run_closed_loop(simulator, controller, metrics);
    if (!result.ok()) state.SkipWithError(sim::to_string(result.status));
    benchmark::DoNotOptimize(&metrics);
  }
  const double simulated_s = experiment.scenario().simulation.duration_s;
  state.counters["x_realtime"] = benchmark::Counter(
      simulated_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CampaignRun)->ArgName("table")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// K runs of the campaign in lockstep on one core (analysis::run_lockstep); the figures are
/// aggregates: x_realtime is simulated seconds of all K runs per CPU second.
void BM_CampaignRunInterleaved(benchmark::State& state) {
  const auto runs = static_cast<std::size_t>(state.range(0));
  std::vector<sim::Simulator> simulators;
  std::vector<control::AnyController> controllers;
  std::vector<analysis::MetricsObserver> observers(runs);
  std::vector<sim::RunResult> results(runs);
  double simulated_s = 0.0;
  for (std::size_t i = 0; i < runs; ++i) {
    analysis::SplitMix64 rng(analysis::run_seed(kCampaignSeed, i));
    const sim::Assembly experiment(base_experiment(), vary(i, rng));
    simulators.push_back(experiment.simulator());
    controllers.push_back(experiment.controller());
    simulated_s += experiment.scenario().simulation.duration_s;
  }
  for (auto _ : state) {
    for (auto& o : observers) o.reset();
    analysis::run_lockstep(std::span(simulators), std::span(controllers), std::span(observers),
                           std::span(results));
    for (const auto& r : results) {
      if (!r.ok()) state.SkipWithError(sim::to_string(r.status));
    }
    benchmark::DoNotOptimize(observers.data());
  }
  state.counters["x_realtime"] = benchmark::Counter(
      simulated_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["runs"] = static_cast<double>(runs);
}
BENCHMARK(BM_CampaignRunInterleaved)
    ->ArgName("runs")
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Arg(8)
    ->Unit(benchmark::kMillisecond);

/// A campaign-shaped batch: N runs of the campaign through analysis::run_batch on T threads,
/// each run's scenario drawn from its index, validated, assembled from the base, run to its
/// metrics (no database: the store is measured with `hydrosteer campaign`). interleave = K > 1
/// hands each task K consecutive runs, run in lockstep (analysis::run_interleaved); each run's
/// scenario still comes from its own index, so the metrics are the same whatever K
/// (`identical` = 1: every run bit-equal to the K = 1 batch of the same benchmark run).
std::vector<analysis::RunMetrics> campaign_batch(std::size_t runs, int threads,
                                                 std::size_t interleave) {
  const analysis::Experiment& base = base_experiment();
  const auto scenario_of = [](std::size_t index) {
    analysis::SplitMix64 rng(analysis::run_seed(kCampaignSeed, index));
    sim::Scenario s = vary(index, rng);
    require_valid(s);
    return s;
  };
  const std::size_t groups = (runs + interleave - 1) / interleave;
  // One task per group; the group's runs are [g K, min((g + 1) K, N)).
  const auto group_metrics = analysis::run_batch(
      groups, kCampaignSeed, [](std::size_t g, analysis::SplitMix64&) { return g; },
      [&](std::size_t g) {
        std::vector<analysis::Experiment> experiments;
        const std::size_t first = g * interleave;
        const std::size_t last = std::min(first + interleave, runs);
        experiments.reserve(last - first);
        for (std::size_t i = first; i < last; ++i) experiments.emplace_back(base, scenario_of(i));
        std::vector<analysis::RunMetrics> metrics;
        if (interleave == 1) {
          metrics.push_back(analysis::run(experiments.front()).metrics);
        } else {
          for (auto& outcome : analysis::run_interleaved(experiments, {}, interleave)) {
            metrics.push_back(outcome.metrics);
          }
        }
        return metrics;
      },
      {.threads = threads});
  std::vector<analysis::RunMetrics> all;
  all.reserve(runs);
  for (const auto& group : group_metrics) all.insert(all.end(), group.begin(), group.end());
  return all;
}

bool same_metrics(const std::vector<analysis::RunMetrics>& a,
                  const std::vector<analysis::RunMetrics>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(&a[i].whole_run, &b[i].whole_run, sizeof a[i].whole_run) != 0 ||
        std::memcmp(&a[i].after_transient, &b[i].after_transient, sizeof a[i].after_transient) != 0) {
      return false;
    }
  }
  return true;
}

void BM_CampaignBatch(benchmark::State& state) {
  const auto runs = static_cast<std::size_t>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const auto interleave = static_cast<std::size_t>(state.range(2));
  static std::vector<analysis::RunMetrics> first_batch;  // the K = 1 batch, to compare with
  double elapsed_s = 0.0;
  bool identical = true;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    auto metrics = campaign_batch(runs, threads, interleave);
    elapsed_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (interleave == 1 && first_batch.empty()) first_batch = metrics;
    if (!first_batch.empty() && first_batch.size() == metrics.size()) {
      identical = identical && same_metrics(first_batch, metrics);
    }
    benchmark::DoNotOptimize(metrics.data());
  }
  const double total_runs = static_cast<double>(runs) * static_cast<double>(state.iterations());
  state.counters["runs/s"] = total_runs / elapsed_s;
  state.counters["ms/run"] = 1e3 * elapsed_s / total_runs;
  state.counters["identical"] = first_batch.size() == runs && identical ? 1.0 : 0.0;
}
BENCHMARK(BM_CampaignBatch)
    ->ArgNames({"runs", "threads", "interleave"})
    ->Args({10000, 2, 1})
    ->Args({10000, 2, 4})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
}  // namespace hydrosteer::bench
