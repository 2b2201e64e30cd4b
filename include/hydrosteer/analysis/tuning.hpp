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

/// cost = RMSE_after_transient * (1 + w_c max(0, TV/TV_smooth - 1) + w_s f_sat), in m; a
/// failed run (status not completed, or a fault) costs kFailedRunCost_m.
[[nodiscard]] double tuning_cost(const RunOutcome& outcome) noexcept;

/// The searched gains of each controller kind, with bounds (in the gains' units).
[[nodiscard]] std::vector<SearchDimension> search_space(const control::ControllerConfig& config);
/// Current values of the searched gains.
[[nodiscard]] std::vector<double> point_of(const control::ControllerConfig& config);
/// `config` with the searched gains set to `point`.
[[nodiscard]] control::ControllerConfig with_point(const control::ControllerConfig& config,
                                                   std::span<const double> point);

struct TunedController {
  control::ControllerConfig gains;
  SearchResult search;
  double start_cost = 0.0;  ///< cost of the starting gains (clamped into the box)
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
};

/// Robust tuning: minimises `statistic` of tuning_cost over the experiments `samples` (one per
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
