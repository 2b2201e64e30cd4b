#pragma once
/// \file
/// The controller comparison on the realistic rig (issue 11; docs/experiments.md, "Fair tuning
/// on the realistic rig"): every controller tuned by the same optimiser with a budget that
/// scales with its searched gains, on the realistic 4.2.1-4.2.3 scenarios together and a few
/// tuning seeds each, with the command-increment bound in the cost; then every tuned
/// controller run on all four realistic scenarios on fresh seeds (disjoint from the tuning
/// seeds), with the sensors' noise and without it (the noise-floor analysis).
///
/// A seed s of a run sets the sensors' noise seed and, in 4.2.3, the random force's seed, both
/// to s (analysis::with_seed): the tuning sees some noise and force sequences, the report others.

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/analysis/tuning.hpp"

namespace hydrosteer::analysis {

/// A controller of the realistic comparison: its label, where tuning starts and which of its
/// searched gains are held at the start value ("PID" holds the feedforward gains at 0).
struct RealisticController {
  std::string label;
  control::ControllerConfig start;
  std::vector<std::string> held;
};

/// The controllers of the realistic comparison, in table order: PID, PID+FF, ABC, ABSMC-DO,
/// ARC-LESO.
/// Adding a controller to the comparison is one line here.
[[nodiscard]] std::vector<RealisticController> realistic_controllers();

/// `scenario` with seed `seed` for its sensor noise and, if it has one, its random force.
[[nodiscard]] sim::Scenario with_seed(sim::Scenario scenario, std::uint64_t seed);
/// `scenario` with every sensor channel's white noise switched off (offsets, latency, A/D and
/// D/A stay): what remains of the error is deterministic.
[[nodiscard]] sim::Scenario without_noise(sim::Scenario scenario);

struct RealisticSettings {
  /// The budget rule: this many cost evaluations per searched gain (tuning_budget).
  int evaluations_per_gain = kEvaluationsPerGain;
  std::uint64_t search_seed = 1;  ///< seeds the Latin hypercube (the same for every controller)
  /// Seeds of the tuning runs (each on the realistic 4.2.1, 4.2.2 and 4.2.3 together).
  std::vector<std::uint64_t> tuning_seeds{1001, 1002};
  /// Seeds of every reported run: disjoint from tuning_seeds (checked).
  std::vector<std::uint64_t> fresh_seeds{2001, 2002, 2003, 2004, 2005};
  CostSettings cost = bounded_increment_cost();
  RobustStatistic statistic = RobustStatistic::kMean;  ///< over the tuning runs
  double transient_s = 0.5;
  double duration_s = kPaperDuration_s;  ///< shorter for smoke tests (--quick)
  int threads = 0;
};

/// One reported run: a fresh seed, with or without the sensor noise.
struct RealisticRun {
  std::uint64_t seed = 0;
  sim::RunStatus status = sim::RunStatus::kCompleted;
  TrackingMetrics metrics;  ///< after the transient window
};

/// Every fresh-seed run of one controller on one scenario.
struct RealisticCell {
  std::size_t scenario = 0;    ///< index into RealisticComparison::scenarios (4.2.1 .. 4.2.4)
  std::size_t controller = 0;  ///< index into RealisticComparison::controllers
  std::vector<RealisticRun> noisy;       ///< one per fresh seed
  std::vector<RealisticRun> noise_free;  ///< the same seeds, sensor noise off
};

struct RealisticTuned {
  std::string label;
  std::vector<std::string> held;
  std::vector<SearchDimension> space;  ///< the gains searched
  int budget = 0;                      ///< evaluations_per_gain x space.size()
  TunedController tuned;
};

/// progress(stage, done, total): "realistic tuning PID" etc., then "realistic runs".
using RealisticProgress = std::function<void(const std::string&, int, int)>;

/// One controller tuned by the comparisons' protocol (the realistic comparison's and the one
/// over U): the gains around `start` but `held` searched, evaluations_per_gain x the searched
/// gains (tuning_budget), tune_robust on `sample` with the settings' seed, statistic, cost and
/// threads. `Settings` is RealisticSettings or UncertaintySettings (the same five fields).
/// progress(stage, done, total) with stage = stage_prefix + label.
template <class Settings>
[[nodiscard]] RealisticTuned tune_by_protocol(
    const std::string& label, const control::ControllerConfig& start,
    const std::vector<std::string>& held, const Settings& settings,
    std::span<const Experiment> sample, const RunOptions& options, const std::string& stage_prefix,
    const RealisticProgress& progress) {
  RealisticTuned t;
  t.label = label;
  t.held = held;
  t.space = search_space(start, held);
  t.budget = tuning_budget(t.space.size(), settings.evaluations_per_gain);
  RobustTuningSettings robust;
  robust.search.evaluations = t.budget;
  robust.search.seed = settings.search_seed;
  robust.search.held = held;
  robust.statistic = settings.statistic;
  robust.cost = settings.cost;
  robust.threads = settings.threads;
  const std::string stage = stage_prefix + label;
  TuningProgress report;
  if (progress) report = [&](int done, int total, double) { progress(stage, done, total); };
  t.tuned = tune_robust(sample, start, robust, options, report);
  return t;
}

struct RealisticComparison {
  RealisticSettings settings;
  std::vector<sim::Scenario> scenarios;  ///< the four realistic scenarios as run (seed aside)
  std::vector<RealisticTuned> controllers;
  std::vector<RealisticCell> cells;  ///< scenario-major: cells[s * controllers + c]
};

/// Tunes every realistic_controllers() entry and runs it on fresh seeds. `cutting_load` is the
/// 4.2.4 record, `cutting_load_path` where it was read (recorded in the scenario). Throws
/// std::invalid_argument for empty or overlapping seed sets or a budget rule below 1.
[[nodiscard]] RealisticComparison compare_realistic(const RealisticSettings& settings,
                                                    const sim::SampledForce& cutting_load,
                                                    const std::string& cutting_load_path,
                                                    const RealisticProgress& progress = {});

}  // namespace hydrosteer::analysis
