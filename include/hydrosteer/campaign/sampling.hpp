#pragma once
/// \file
/// Campaigns: many runs of one base scenario with sampled parameters, for one or more
/// controllers (Monte Carlo, Latin hypercube, grids; docs/campaigns.md).
///
/// Indexing (fixed: the database, resume and replay rely on it):
///   run_index    in [0, sample_count() * controller_count)
///   sample_index = run_index / controller_count      (which parameter values and noise)
///   controller   = run_index % controller_count
/// Every controller sees the same parameter values and the same noise for one sample index
/// (common random numbers), so controllers compare run by run. Sample i's values and seed
/// depend only on (plan.seed, i), through analysis::run_seed: bit-identical on any thread or
/// rank count and in any order, so any run can be replayed alone.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hydrosteer/analysis/metrics.hpp"

namespace hydrosteer::campaign {

enum class DistributionKind { normal, truncated_normal, uniform, log_uniform };

/// A parameter's distribution, in the parameter's unit.
///   normal:           mean, std_dev (> 0); unbounded support
///   truncated_normal: mean, std_dev (> 0), lower < upper (the truncation)
///   uniform:          lower < upper
///   log_uniform:      0 < lower < upper (uniform in log)
struct Distribution {
  DistributionKind kind = DistributionKind::uniform;
  double mean = 0.0;
  double std_dev = 0.0;
  double lower = 0.0;
  double upper = 0.0;
};

/// The inverse CDF at probability u in (0, 1): Monte Carlo draws u uniformly, the Latin
/// hypercube draws it stratified. Total on (0, 1); no allocation.
[[nodiscard]] double quantile(const Distribution& distribution, double u) noexcept;
/// The closure of the support: [lower, upper], with infinities for the normal.
[[nodiscard]] std::pair<double, double> support(const Distribution& distribution) noexcept;

struct RandomParameter {
  std::string key;  ///< a numeric scenario key (sim::find_scenario_field)
  Distribution distribution;
};

/// A sweep over one key: the values in order.
struct GridAxis {
  std::string key;
  std::vector<double> values;
};

enum class SamplingMethod { monte_carlo, latin_hypercube };

/// Which values each sample index gets.
///   sample_count = (product of the grid axes' sizes) * draws
///   sample_index = grid_point * draws + draw; the first grid axis varies slowest
/// Random parameters are drawn per sample (Monte Carlo: independent u per parameter; Latin
/// hypercube: the `draws` samples of each grid point stratify each parameter's u into `draws`
/// equal strata, through a seeded permutation computed from the index alone, so no table of
/// size draws is stored).
struct SamplingPlan {
  SamplingMethod method = SamplingMethod::monte_carlo;
  std::uint64_t seed = 1;
  std::size_t draws = 1;  ///< random samples per grid point (>= 1)
  std::vector<GridAxis> grid;
  std::vector<RandomParameter> random;

  [[nodiscard]] std::size_t grid_points() const noexcept;   ///< product of axis sizes (1 if none)
  [[nodiscard]] std::size_t sample_count() const noexcept;  ///< grid_points() * draws
  /// The keys, in the order `sample` fills values: the grid axes, then the random parameters.
  [[nodiscard]] std::vector<std::string> parameter_keys() const;
  /// Fills `values` (size parameter_keys().size()) for sample `sample_index` (<
  /// sample_count()). No allocation; deterministic in (seed, sample_index).
  void sample(std::size_t sample_index, std::span<double> values) const noexcept;
  /// The seed of sample `sample_index`'s noise and random disturbance: run_seed(seed, index).
  [[nodiscard]] std::uint64_t sample_seed(std::size_t sample_index) const noexcept;
};

/// One stored metric: a column of the runs table, read from a run's analysis::RunMetrics.
struct MetricColumn {
  std::string_view name;  ///< "after_transient_rmse_m", "whole_run_peak_abs_error_m", ...
  std::string_view unit;
  double (*value)(const analysis::RunMetrics&) noexcept;
};

/// Every metric a campaign stores: each kMetric row of `Describe<analysis::TrackingMetrics>` in
/// both windows (whole_run_*, after_transient_*), in the rows' order; built from the rows at
/// compile time, so a new metric row is a new column. Used by the store, the engines and the
/// report.
[[nodiscard]] std::span<const MetricColumn> metric_columns() noexcept;

}  // namespace hydrosteer::campaign
