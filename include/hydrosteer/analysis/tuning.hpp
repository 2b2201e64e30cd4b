#pragma once
/// \file
/// Fair tuning: every controller gets the same budget of cost evaluations on the nominal
/// scenario, searched by the same optimiser over log-scaled bounds.
///
/// The search (`minimise`) has two phases, both seeded and deterministic:
///   1. exploration: the start point (the controller's default gains) and a seeded Latin
///      hypercube of points over the box, `exploration_fraction` of the budget;
///   2. refinement: NLopt's Subplex (NLOPT_LN_SBPLX, a derivative-free local method robust to
///      the noisy, kinked costs closed-loop runs give) from the best point so far, restarted
///      from the next-best explored point whenever it converges early, until the budget is
///      spent exactly.
/// Coordinates are normalised to [0, 1] (logarithmically for gains that span decades), so one
/// step size suits every gain.
///
/// The cost of a run (`tuning_cost`) is its RMSE after the transient window, inflated by a
/// penalty for chattering and saturation (see the function's comment); a run that fails
/// (diverges, faults) costs `kFailedRunCost_m`.

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/control/controller_config.hpp"

namespace hydrosteer::analysis {

/// One searched coordinate.
struct SearchDimension {
  std::string key;   ///< the gain's configuration key
  double lower;      ///< search bounds, in the gain's unit
  double upper;
  bool log_scale = true;
};

struct TuningSettings {
  int evaluations = 300;              ///< the budget: cost evaluations per controller
  std::uint64_t seed = 1;             ///< seeds the Latin hypercube
  double exploration_fraction = 0.3;  ///< share of the budget spent on phase 1
  /// Searchable gains kept at the start's value; absent: held_by_default(start).
  std::optional<std::vector<std::string>> held;
};

/// Called after each evaluation with (evaluations done, budget, best cost so far).
using TuningProgress = std::function<void(int, int, double)>;

struct SearchResult {
  std::vector<double> best_point;
  double best_cost = 0.0;
  int evaluations = 0;
  std::vector<double> cost_history;  ///< cost of every evaluation, in order
};

/// Minimises `cost` over the box; exactly `settings.evaluations` calls. A start outside the
/// box is clamped into it. Throws std::invalid_argument for an empty space, inverted or
/// non-positive log bounds, a start of the wrong size or a budget below 2.
[[nodiscard]] SearchResult minimise(std::span<const SearchDimension> space,
                                    std::span<const double> start,
                                    const std::function<double(std::span<const double>)>& cost,
                                    const TuningSettings& settings,
                                    const TuningProgress& progress = {});

/// Cost of a failed run (diverged, faulted, non-finite): 1 m, far above any tracking error.
inline constexpr double kFailedRunCost_m = 1.0;
/// Command variation per second that counts as smooth: a full-scale (10 V) 1 Hz sine varies
/// by 40 V/s; five times that leaves room for disturbance rejection.
inline constexpr double kSmoothCommandVariation_V_per_s = 200.0;
/// Weight of the chattering penalty per multiple of the smooth variation beyond it.
inline constexpr double kChatteringWeight = 0.05;
/// Weight of the saturation penalty per unit fraction of samples in saturation.
inline constexpr double kSaturationWeight = 1.0;

/// Command-increment bound of the realistic tuning (docs/experiments.md, "Fair tuning on the
/// realistic rig"): sqrt(mean (u_k - u_k-1)^2) <= 0.3 V per 1 ms period. It is the increment RMS
/// of a 0.5 V (5 % of full scale) sine dither at 150 Hz, 2 sin(pi 150 Hz T) 0.5 V / sqrt 2 = 0.32 V:
/// what proportional-valve amplifiers superimpose continuously and valves of this class are
/// rated to carry; above it the command's high-frequency energy only heats the solenoids and
/// wears the spool.
inline constexpr double kValveIncrementLimit_V = 0.3;
/// Weight of the increment penalty per unit fraction beyond the bound: 10 % over doubles the cost.
inline constexpr double kIncrementWeight = 10.0;

/// What a run's cost penalises besides its RMSE after the transient.
struct CostSettings {
  double smooth_variation_V_per_s = kSmoothCommandVariation_V_per_s;
  double chattering_weight = kChatteringWeight;  ///< 0: no total-variation penalty
  double saturation_weight = kSaturationWeight;
  double increment_limit_V = 0.0;  ///< bound on the command-increment RMS; 0: none
  double increment_weight = kIncrementWeight;
};

/// The realistic tuning's cost: the increment bound kValveIncrementLimit_V instead of the
/// total-variation penalty, and the saturation penalty.
[[nodiscard]] CostSettings bounded_increment_cost() noexcept;

/// cost = RMSE_after_transient * (1 + w_c max(0, TV/TV_smooth - 1) + w_s f_sat
///                                  + w_i max(0, increment_rms / increment_limit - 1)), in m
/// (the last term only with an increment limit); a failed run (status not completed, or a
/// fault) and a run that is not healthy (run_health: oscillating, saturated limit cycle) cost
/// kFailedRunCost_m. The default settings are the paper tuning's cost.
[[nodiscard]] double tuning_cost(const RunOutcome& outcome,
                                 const CostSettings& cost = {}) noexcept;

/// The budget rule of the realistic tuning: this many cost evaluations per searched gain.
inline constexpr int kEvaluationsPerGain = 40;
/// evaluations_per_gain x searched_gains (at least 2, minimise's minimum).
[[nodiscard]] int tuning_budget(std::size_t searched_gains, int evaluations_per_gain) noexcept;

/// The searchable gains of each controller kind, with bounds (in the gains' units), except the
/// keys in `held` (they keep the configuration's value). An unknown held key throws
/// std::invalid_argument.
[[nodiscard]] std::vector<SearchDimension> search_space(const control::ControllerConfig& config,
                                                        std::span<const std::string> held = {});
/// Current values of the searched gains.
[[nodiscard]] std::vector<double> point_of(const control::ControllerConfig& config,
                                           std::span<const std::string> held = {});
/// `config` with the searched gains set to `point`.
[[nodiscard]] control::ControllerConfig with_point(const control::ControllerConfig& config,
                                                   std::span<const double> point,
                                                   std::span<const std::string> held = {});

/// The searchable gains a tuning holds unless told otherwise: PID's feedforward gains (the
/// paper's PID has none; the realistic comparison's "PID+FF" row searches them).
[[nodiscard]] std::vector<std::string> held_by_default(const control::ControllerConfig& config);
/// settings.held, or held_by_default(config) when it is absent.
[[nodiscard]] std::vector<std::string> held_gains(const control::ControllerConfig& config,
                                                  const TuningSettings& settings);

/// A starting gain outside the search box, which the search clamps into it.
struct ClampedGain {
  std::string key;
  double value;    ///< the starting gain, in its unit
  double clamped;  ///< the bound it was clamped to (what start_cost was computed with)
};

/// The coordinates of `start` outside `space`'s box, with the bounds they are clamped to.
[[nodiscard]] std::vector<ClampedGain> clamped_start(std::span<const SearchDimension> space,
                                                     std::span<const double> start);

struct TunedController {
  control::ControllerConfig gains;
  SearchResult search;
  /// Cost of the starting gains clamped into the search box: the starting gains' own cost
  /// only when `clamped` is empty.
  double start_cost = 0.0;
  std::vector<ClampedGain> clamped;  ///< the starting gains the box clamped, in search order
};

/// Tunes `start`'s gains on `experiment` (normally the nominal scenario) with the budget.
[[nodiscard]] TunedController tune(const Experiment& experiment,
                                   const control::ControllerConfig& start,
                                   const TuningSettings& settings, const RunOptions& options = {},
                                   const TuningProgress& progress = {});

/// The statistic robust tuning minimises over a fixed sample of runs.
enum class RobustStatistic {
  kMean,  ///< the mean cost
  kP95,   ///< the 95th percentile (linear interpolation between order statistics, as numpy)
  kMax,   ///< the worst run
};

/// `statistic` of `costs` (non-empty; reordered in place).
[[nodiscard]] double robust_statistic(std::span<double> costs, RobustStatistic statistic);

struct RobustTuningSettings {
  TuningSettings search;  ///< the same optimiser and budget rule as `tune`
  RobustStatistic statistic = RobustStatistic::kMean;
  int threads = 0;  ///< the samples of one evaluation run in parallel (analysis::run_batch)
  CostSettings cost;  ///< each sample's tuning_cost
};

/// Robust tuning: minimises `statistic` of tuning_cost (with settings.cost) over the experiments
/// `samples` (one per
/// sampled plant, noise and disturbance: a campaign's samples). The samples are fixed for the
/// whole search (common random numbers), so two gain points are compared on the same runs and
/// the cost surface is deterministic. Exactly settings.search.evaluations evaluations, each
/// samples.size() runs. A run whose gains the sample rejects costs kFailedRunCost_m.
[[nodiscard]] TunedController tune_robust(std::span<const Experiment> samples,
                                          const control::ControllerConfig& start,
                                          const RobustTuningSettings& settings,
                                          const RunOptions& options = {},
                                          const TuningProgress& progress = {});

}  // namespace hydrosteer::analysis
