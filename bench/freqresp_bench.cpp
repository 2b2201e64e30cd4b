/// Frequency response (analysis/frequency_response.hpp): a 40-point stepped-sine sweep of the
/// closed loop (issue 25: at most 2 s wall on 2 cores). The paper's 4.2.1 rig with the paper's
/// ABSMC-DO gains and with PID, 1 % of the half stroke, 0.5-50 Hz, 2 threads. Wall time
/// (UseRealTime): the sweep is parallel. Counters:
///   points        stepped-sine points measured (40, plus the crossings' refinement when on)
///   sim_s         simulated seconds in all its runs
///   minus_3dB_Hz  the tracking bandwidth found, so a broken sweep cannot look fast

#include <benchmark/benchmark.h>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/frequency_response.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"

namespace hydrosteer::bench {
namespace {

void sweep(benchmark::State& state, const control::ControllerConfig& controller, bool full) {
  sim::Scenario s = analysis::paper_scenario(analysis::PaperExperiment::kNoDisturbance);
  s.controller = controller;
  const analysis::Experiment x = analysis::make_experiment(s);
  analysis::FrequencyResponseRequest q;
  q.what = analysis::ResponseKind::kClosedLoop;
  q.amplitudes = {0.01};
  q.from_Hz = 0.5;
  q.to_Hz = 50.0;
  q.points = 40;
  q.threads = 2;
  // The bare sweep, or what `hydrosteer freqresp` does by default (refined crossings and the
  // linearised loop beside).
  q.refine_crossings = full;
  q.linearised = full;
  analysis::FrequencyResponse r;
  for (auto _ : state) {
    r = analysis::measure_frequency_response(x, nullptr, q);
    benchmark::DoNotOptimize(r);
  }
  const auto& c = r.curves.front();
  double simulated = 0.0;
  for (const auto& p : c.points) {
    // Each point: its settling plus the blocks it ran (blocks of whole periods, >= 0.2 s).
    const double settle = std::max(q.stepped.settle_time_s, q.stepped.settle_periods / p.frequency_Hz);
    const double block = std::max<double>(q.stepped.measure_periods,
                                          std::ceil(q.stepped.min_block_s * p.frequency_Hz)) /
                         p.frequency_Hz;
    simulated += settle + p.blocks * block;
  }
  state.counters["points"] = static_cast<double>(c.points.size());
  state.counters["sim_s"] = simulated;
  state.counters["minus_3dB_Hz"] = c.features.minus_3dB_Hz;
}

void BM_FreqrespClosedLoop40Points_AbsmcDo(benchmark::State& state) {
  sweep(state, control::AbsmcDoGains{}, state.range(0) != 0);
}
void BM_FreqrespClosedLoop40Points_Pid(benchmark::State& state) {
  sweep(state, control::PidGains{}, state.range(0) != 0);
}
BENCHMARK(BM_FreqrespClosedLoop40Points_AbsmcDo)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FreqrespClosedLoop40Points_Pid)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace hydrosteer::bench
