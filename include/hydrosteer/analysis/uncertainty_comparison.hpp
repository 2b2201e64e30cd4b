#pragma once
/// \file
/// The controller comparison over the uncertainty set U (issue 24; docs/experiments.md,
/// "Robust control over U"): every controller tuned by the same optimiser and budget rule on
/// one fixed tuning sample of U (common random numbers: every gain point on the same runs), then
/// judged on a larger held-out sample (other draws, other noise seeds), rig by rig against the
/// best baseline there.
///
/// What the design model knows, every controller may use: the nominal latency (at the
/// actuator) and Table 1's spool, as ARC-LESO's command path or the measurement predictor the
/// other laws switch on (control/measurement_predictor.hpp), whose horizon is searched like
/// any gain. Each controller's row says which model parameters it uses (`uses`).
///
/// No files here: the samples come from the caller (the app layer draws them from the
/// campaign file scenarios/campaigns/realistic_uncertainty.toml).

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/metrics.hpp"
#include "hydrosteer/analysis/realistic_comparison.hpp"
#include "hydrosteer/analysis/tuning.hpp"

namespace hydrosteer::analysis {

/// A controller of the comparison: where tuning starts, the searched gains it holds, and the
/// design-model parameters it uses (for the report and metrics.json).
struct UncertainController {
  std::string label;
  control::ControllerConfig start;
  std::vector<std::string> held;
  std::vector<std::string> uses;  ///< e.g. "latency 1 ms (predictor, searched)", "spool 150 rad/s"
  bool ours = false;              ///< the controller the done-when criteria are about
};

/// The design-model parameters a controller configuration uses (what it knows of the rig),
/// for the report and metrics.json: the measurement predictor's latency and spool, ARC-LESO's
/// command path, the nominal plant the model-based laws are designed on.
[[nodiscard]] std::vector<std::string> model_parameters_used(
    const control::ControllerConfig& config);

struct UncertaintySettings {
  int evaluations_per_gain = kEvaluationsPerGain;  ///< the budget rule (tuning_budget)
  std::uint64_t search_seed = 1;
  CostSettings cost = bounded_increment_cost();
  RobustStatistic statistic = RobustStatistic::kMean;  ///< over the tuning sample
  double transient_s = 0.5;
  int threads = 0;
};

/// One held-out run: a rig (a draw of U) and a noise seed.
struct UncertainRun {
  std::size_t rig = 0;     ///< index into UncertaintyComparison::rigs
  std::uint64_t seed = 0;  ///< its sensor-noise and random-force seed
  sim::RunStatus status = sim::RunStatus::kCompleted;
  RunHealth health = RunHealth::kHealthy;
  TrackingMetrics metrics;  ///< after the transient window
};

/// A held-out rig as the caller drew it: its scenario (seeds aside) and the sampled values.
struct UncertainRig {
  std::size_t sample = 0;  ///< the draw's index in the held-out campaign
  sim::Scenario scenario;
  std::vector<std::pair<std::string, double>> parameters;  ///< key, value
};

/// Per controller: the statistics of the held-out RMSE (over every run) and where it is worst.
struct UncertainSummary {
  double median_rmse_m = 0.0, p95_rmse_m = 0.0, max_rmse_m = 0.0;
  std::size_t worst_run = 0;  ///< index into its runs
  double median_increment_rms_V = 0.0;
  std::size_t failed_runs = 0;     ///< not completed
  std::size_t unhealthy_runs = 0;  ///< completed but oscillating or in a saturated limit cycle
};

/// The done-when criteria of issue 24 for `ours` against the baselines, rig by rig (a rig's
/// RMSE: the mean over its seeds).
struct UncertaintyVerdict {
  std::size_t ours = 0;                  ///< index of our controller
  std::size_t best_worst_baseline = 0;   ///< the baseline with the smallest worst case
  std::size_t best_median_baseline = 0;  ///< the baseline with the smallest median
  double worst_ratio = 0.0;              ///< our max / that baseline's max (target <= 1/2)
  double median_ratio = 0.0;             ///< our median / that baseline's median (target <= 1/3)
  double max_rig_ratio = 0.0;  ///< max over rigs of ours / the best baseline there (<= 1.2)
  std::size_t max_rig = 0;     ///< where
  double best_fraction = 0.0;  ///< share of rigs where ours is the best (target >= 0.95)
  /// Share of rigs where our command-increment RMS is at most the baselines' median there.
  double calm_fraction = 0.0;
  std::size_t failed_or_oscillating = 0;  ///< our runs that failed or were unhealthy (0)
};

struct UncertaintyComparison {
  UncertaintySettings settings;
  std::size_t tuning_runs = 0;  ///< size of the tuning sample
  std::vector<UncertainController> controllers;
  std::vector<RealisticTuned> tuned;  ///< parallel to controllers
  std::vector<UncertainRig> rigs;
  std::vector<std::uint64_t> seeds;  ///< per rig, in order
  /// runs[c][r * seeds.size() + s]: controller c on rig r with seed s.
  std::vector<std::vector<UncertainRun>> runs;
  std::vector<UncertainSummary> summaries;  ///< parallel to controllers
  UncertaintyVerdict verdict;
};

/// progress(stage, done, total).
using UncertaintyProgress = std::function<void(const std::string&, int, int)>;

/// Tunes each of `controllers` on `tuning_sample` (tune_robust with the budget rule), then runs
/// every tuned controller on every held-out rig with every seed of `seeds` (with_seed) and
/// computes the summaries and the verdict. `inputs` are the held-out scenarios' CSV samples
/// (none for U). Throws std::invalid_argument for an empty sample, no seeds, or no controller
/// marked `ours` and no baseline.
[[nodiscard]] UncertaintyComparison compare_uncertain(const UncertaintySettings& settings,
                                                      std::vector<UncertainController> controllers,
                                                      std::span<const Experiment> tuning_sample,
                                                      std::vector<UncertainRig> rigs,
                                                      std::vector<std::uint64_t> seeds,
                                                      const UncertaintyProgress& progress = {});

/// The statistics and the verdict of a comparison's runs (compare_uncertain calls it).
void summarise(UncertaintyComparison& comparison);

// --- one change at a time (the ratio table) -------------------------------------------

/// One rig change of the one-at-a-time table: a label and what it does to a scenario.
struct RigChange {
  std::string label;
  std::function<void(sim::Scenario&)> apply;
};

/// The rows: none; pressure offsets 0/0 and +-75 kPa; spool 100, 200, 300 rad/s;
/// spool damping 0.5; latency 0 and 2 periods at the actuator and, apart, at the sensors (the
/// side no loop can see); friction x0 / x2; mass 80 / 140 kg; bulk modulus -30 / +30 %;
/// supply -10 %; sensor noise x2; a faster multi-sine (0.5-3 Hz, 20 mm).
[[nodiscard]] std::vector<RigChange> one_at_a_time_changes();

struct ChangeRow {
  std::string label;
  std::vector<double> mean_rmse_m;  ///< per controller: the mean over the seeds
  std::vector<double> max_saturated_fraction;
  std::vector<RunHealth> worst_health;  ///< per controller, the worst over the seeds
};

/// Every tuned controller on `base` changed one way at a time, mean RMSE after the transient
/// over `seeds`.
[[nodiscard]] std::vector<ChangeRow> one_at_a_time(const sim::Scenario& base,
                                                   std::span<const control::ControllerConfig> gains,
                                                   std::span<const RigChange> changes,
                                                   std::span<const std::uint64_t> seeds,
                                                   double transient_s, int threads);

}  // namespace hydrosteer::analysis
