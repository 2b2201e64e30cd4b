#include "hydrosteer/analysis/tuning.hpp"

#include <nlopt.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <type_traits>

#include "hydrosteer/analysis/batch.hpp"
#include "hydrosteer/control/controller_config.hpp"

namespace hydrosteer::analysis {
namespace {

// --- coordinates ------------------------------------------------------------------------------

double to_unit(const SearchDimension& d, double value) {
  const double v = std::clamp(value, d.lower, d.upper);
  return d.log_scale ? std::log(v / d.lower) / std::log(d.upper / d.lower)
                     : (v - d.lower) / (d.upper - d.lower);
}

double from_unit(const SearchDimension& d, double unit) {
  const double u = std::clamp(unit, 0.0, 1.0);
  return d.log_scale ? d.lower * std::pow(d.upper / d.lower, u)
                     : d.lower + u * (d.upper - d.lower);
}

double unit_uniform(std::mt19937_64& generator) {
  constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
  return static_cast<double>(generator() >> 11) * kTwoToMinus53;
}

/// Latin hypercube of `count` points in [0,1]^n: each dimension's strata permuted, the point
/// uniform inside its stratum. Portable: its own Fisher-Yates on mt19937_64.
std::vector<std::vector<double>> latin_hypercube(std::size_t count, std::size_t dims,
                                                 std::uint64_t seed) {
  std::mt19937_64 generator(seed);
  std::vector<std::vector<double>> points(count, std::vector<double>(dims));
  std::vector<std::size_t> strata(count);
  for (std::size_t j = 0; j < dims; ++j) {
    std::iota(strata.begin(), strata.end(), std::size_t{0});
    for (std::size_t i = count; i > 1; --i) {
      const auto pick = static_cast<std::size_t>(unit_uniform(generator) * static_cast<double>(i));
      std::swap(strata[i - 1], strata[std::min(pick, i - 1)]);
    }
    for (std::size_t i = 0; i < count; ++i) {
      points[i][j] = (static_cast<double>(strata[i]) + unit_uniform(generator)) /
                     static_cast<double>(count);
    }
  }
  return points;
}

// --- the budgeted search ----------------------------------------------------------------------

struct Search {
  std::span<const SearchDimension> space;
  const std::function<double(std::span<const double>)>* cost;
  const TuningProgress* progress;
  int budget;
  SearchResult result;
  std::vector<double> physical;

  [[nodiscard]] bool exhausted() const { return result.evaluations >= budget; }

  double evaluate_unit(const double* unit) {
    for (std::size_t j = 0; j < space.size(); ++j) physical[j] = from_unit(space[j], unit[j]);
    double c = kFailedRunCost_m;
    try {
      c = (*cost)(std::span<const double>(physical));
    } catch (...) {
      c = kFailedRunCost_m;  // invalid gains: as bad as a failed run; never leaves the search
    }
    if (!std::isfinite(c)) c = kFailedRunCost_m;
    ++result.evaluations;
    result.cost_history.push_back(c);
    if (result.best_point.empty() || c < result.best_cost) {
      result.best_cost = c;
      result.best_point = physical;
    }
    if (*progress) (*progress)(result.evaluations, budget, result.best_cost);
    return c;
  }
};

double nlopt_objective(unsigned n, const double* x, double* gradient, void* data) {
  (void)n;
  (void)gradient;  // derivative-free method: never requested
  auto& search = *static_cast<Search*>(data);
  return search.evaluate_unit(x);
}

}  // namespace

SearchResult minimise(std::span<const SearchDimension> space, std::span<const double> start,
                      const std::function<double(std::span<const double>)>& cost,
                      const TuningSettings& settings, const TuningProgress& progress) {
  if (space.empty()) throw std::invalid_argument("tuning: the search space is empty");
  if (start.size() != space.size()) {
    throw std::invalid_argument("tuning: the start point has the wrong number of gains");
  }
  for (const auto& d : space) {
    if (!(d.upper > d.lower) || (d.log_scale && !(d.lower > 0.0))) {
      throw std::invalid_argument("tuning: bounds of '" + d.key +
                                  "' must satisfy 0 < lower < upper (log) or lower < upper");
    }
  }
  if (settings.evaluations < 2) throw std::invalid_argument("tuning: budget must be >= 2");
  const std::size_t n = space.size();
  Search search{space, &cost, &progress, settings.evaluations, {}, std::vector<double>(n)};

  // Phase 1: the start point, then a Latin hypercube.
  const int explore = std::clamp(
      static_cast<int>(std::lround(settings.exploration_fraction * settings.evaluations)), 1,
      settings.evaluations - 1);
  struct Explored {
    std::vector<double> unit;
    double cost;
  };
  std::vector<Explored> explored;
  std::vector<double> unit_start(n);
  for (std::size_t j = 0; j < n; ++j) unit_start[j] = to_unit(space[j], start[j]);
  explored.push_back({unit_start, search.evaluate_unit(unit_start.data())});
  const auto lhs = latin_hypercube(static_cast<std::size_t>(explore - 1), n, settings.seed);
  for (const auto& p : lhs) explored.push_back({p, search.evaluate_unit(p.data())});
  std::stable_sort(explored.begin(), explored.end(),
                   [](const Explored& a, const Explored& b) { return a.cost < b.cost; });

  // Phase 2: Subplex from the best explored points in turn until the budget is spent.
  std::mt19937_64 restart_generator(settings.seed ^ 0x9E3779B97F4A7C15ULL);
  std::size_t next_start = 0;
  std::vector<double> lower(n, 0.0);
  std::vector<double> upper(n, 1.0);
  while (!search.exhausted()) {
    std::vector<double> x(n);
    if (next_start < explored.size()) {
      x = explored[next_start++].unit;
    } else {
      for (double& xi : x) xi = unit_uniform(restart_generator);
    }
    nlopt_opt opt = nlopt_create(NLOPT_LN_SBPLX, static_cast<unsigned>(n));
    nlopt_set_lower_bounds(opt, lower.data());
    nlopt_set_upper_bounds(opt, upper.data());
    nlopt_set_min_objective(opt, nlopt_objective, &search);
    nlopt_set_maxeval(opt, search.budget - search.result.evaluations);
    nlopt_set_xtol_abs1(opt, 1.0e-4);  // 0.01 % of a decade: finer is noise
    nlopt_set_initial_step1(opt, 0.1);
    double value = 0.0;
    const nlopt_result status = nlopt_optimize(opt, x.data(), &value);
    nlopt_destroy(opt);
    if (status < 0 && status != NLOPT_ROUNDOFF_LIMITED) {
      // Out of memory or an invalid argument: the remaining budget goes to random points so
      // every controller still gets exactly its budget.
      while (!search.exhausted()) {
        for (double& xi : x) xi = unit_uniform(restart_generator);
        search.evaluate_unit(x.data());
      }
    }
  }
  return search.result;
}

CostSettings bounded_increment_cost() noexcept {
  CostSettings c;
  c.chattering_weight = 0.0;
  c.increment_limit_V = kValveIncrementLimit_V;
  c.increment_weight = kIncrementWeight;
  return c;
}

double tuning_cost(const RunOutcome& outcome, const CostSettings& cost) noexcept {
  const auto& m = outcome.metrics.after_transient;
  if (!outcome.result.ok() || !std::isfinite(m.rmse_m) || m.samples == 0) return kFailedRunCost_m;
  // A run that oscillates or rides the limits in a cycle is no solution, whatever its RMSE.
  if (run_health(m) != RunHealth::kHealthy) return kFailedRunCost_m;
  const double excess_variation =
      std::max(0.0, m.command_total_variation_V_per_s / cost.smooth_variation_V_per_s - 1.0);
  double factor = 1.0 + cost.chattering_weight * excess_variation +
                  cost.saturation_weight * m.saturated_fraction;
  if (cost.increment_limit_V > 0.0) {
    factor += cost.increment_weight *
              std::max(0.0, m.command_increment_rms_V / cost.increment_limit_V - 1.0);
  }
  const double c = m.rmse_m * factor;
  return std::isfinite(c) ? std::min(c, kFailedRunCost_m) : kFailedRunCost_m;
}

int tuning_budget(std::size_t searched_gains, int evaluations_per_gain) noexcept {
  return std::max(2, static_cast<int>(searched_gains) * evaluations_per_gain);
}

// --- search spaces ----------------------------------------------------------------------------

namespace {

template <class Gains>
struct SearchedGain {
  const char* key;
  double Gains::*member;
  double lower;
  double upper;
  bool log_scale;
};

template <class Gains>
struct Searched;

/// The measurement predictor's horizon D_a is searched on [0, 3 ms] (linear: 0 is "off"):
/// U's actuator latency is 0-2 ms (docs/experiments.md, "Robust control over U").
constexpr double kMaxSearchedLatency_s = 3.0e-3;

/// Proportional: the valve loop's velocity gain spans decades; beyond ~5000 V/m the
/// discrete loop at 1 kHz turns oscillatory.
template <>
struct Searched<control::ProportionalGains> {
  static constexpr std::array<SearchedGain<control::ProportionalGains>, 1> gains{{
      {"proportional_V_per_m", &control::ProportionalGains::proportional_V_per_m, 20.0, 5000.0,
       true},
  }};
};

/// PID: the three gains the paper's attenuation-curve tuning sets. K_d's lower bound is
/// small rather than zero (log scale); the filter and anti-windup stay at their defaults.
/// The feedforward gains (PID+FF): K_v around the ideal 1 / K_v,valve = 1 / 0.027 m/s/V = 37
/// V s/m within a decade and a half either way; K_a from negligible to far above what a 1 Hz
/// reference's acceleration can use. Held at 0 for the plain PID row.
template <>
struct Searched<control::PidGains> {
  using G = control::PidGains;
  static constexpr std::array<SearchedGain<G>, 6> gains{{
      {"proportional_V_per_m", &G::proportional_V_per_m, 10.0, 5000.0, true},
      {"integral_V_per_m_s", &G::integral_V_per_m_s, 1.0, 1.0e6, true},
      {"derivative_V_s_per_m", &G::derivative_V_s_per_m, 1.0e-3, 20.0, true},
      {"velocity_feedforward_V_s_per_m", &G::velocity_feedforward_V_s_per_m, 1.0, 1000.0, true},
      {"acceleration_feedforward_V_s2_per_m", &G::acceleration_feedforward_V_s2_per_m, 1.0e-3, 10.0,
       true},
      {"predictor_latency_s", &G::predictor_latency_s, 0.0, kMaxSearchedLatency_s, false},
  }};
};

/// ABC: the three feedback gains the paper prints, and the disturbance adaptation rate (the
/// estimate that does the work under load); the other adaptation rates keep their defaults.
template <>
struct Searched<control::AbcGains> {
  using G = control::AbcGains;
  static constexpr std::array<SearchedGain<G>, 6> gains{{
      {"k1_per_s", &G::k1_per_s, 5.0, 2000.0, true},
      {"k2_per_s", &G::k2_per_s, 5.0, 2000.0, true},
      {"k3_per_s", &G::k3_per_s, 5.0, 2000.0, true},
      {"disturbance_adaptation_per_s2", &G::disturbance_adaptation_per_s2, 10.0, 1.0e6, true},
      {"observer_bandwidth_rad_per_s", &G::observer_bandwidth_rad_per_s, 50.0, 3000.0, true},
      {"predictor_latency_s", &G::predictor_latency_s, 0.0, kMaxSearchedLatency_s, false},
  }};
};

/// ABSMC-DO: the backstepping, reaching-law, surface and observer gains the paper prints,
/// except fal's exponent and linear width (structural choices of the observer).
template <>
struct Searched<control::AbsmcDoGains> {
  using G = control::AbsmcDoGains;
  static constexpr std::array<SearchedGain<G>, 10> gains{{
      {"k1_per_s", &G::k1_per_s, 5.0, 2000.0, true},
      {"k2_per_s", &G::k2_per_s, 5.0, 2000.0, true},
      {"k3_per_s", &G::k3_per_s, 5.0, 2000.0, true},
      {"switching_gain_m_per_s3", &G::switching_gain_m_per_s3, 1.0e-2, 100.0, true},
      {"c1_per_s2", &G::c1_per_s2, 0.1, 1.0e4, true},
      {"c2_per_s", &G::c2_per_s, 0.1, 500.0, true},
      {"beta1_per_s", &G::beta1_per_s, 100.0, 2.0e4, true},
      {"beta2", &G::beta2, 1.0, 1.0e6, true},
      {"observer_bandwidth_rad_per_s", &G::observer_bandwidth_rad_per_s, 50.0, 3000.0, true},
      {"predictor_latency_s", &G::predictor_latency_s, 0.0, kMaxSearchedLatency_s, false},
  }};
};

/// ARC-LESO: the feedback gain, the observer bandwidth, the robust term's amplitude and the
/// two adaptation rates (velocity gain, extra lag); the robust width, the projection boxes,
/// the spool model and the latency are design choices.
template <>
struct Searched<control::ArcLesoGains> {
  using G = control::ArcLesoGains;
  static constexpr std::array<SearchedGain<G>, 5> gains{{
      {"position_gain_per_s", &G::position_gain_per_s, 2.0, 400.0, true},
      // From 2 rad/s: the noise-limited optimum on a clean rig with 1-2x the realistic position
      // noise is near 5 rad/s (docs/controllers.md, "Where the median is lost").
      {"observer_bandwidth_rad_per_s", &G::observer_bandwidth_rad_per_s, 2.0, 2000.0, true},
      {"robust_gain_m_per_s", &G::robust_gain_m_per_s, 1.0e-5, 0.05, true},
      {"adaptation_rate_per_s", &G::adaptation_rate_per_s, 1.0e-2, 50.0, true},
      {"lag_adaptation_rate_per_s", &G::lag_adaptation_rate_per_s, 0.1, 300.0, true},
  }};
};

template <class F>
decltype(auto) visit_gains(const control::ControllerConfig& config, F&& f) {
  return std::visit(
      [&](const auto& g) -> decltype(auto) {
        using G = std::decay_t<decltype(g)>;
        return f(g, Searched<G>::gains);
      },
      config);
}

}  // namespace

namespace {
/// The rows of `table` that are searched: all but the `held` keys (each must be a row).
template <class Table>
std::vector<std::size_t> searched_rows(const Table& table, std::span<const std::string> held) {
  for (const auto& key : held) {
    if (std::none_of(table.begin(), table.end(), [&](const auto& row) { return key == row.key; })) {
      throw std::invalid_argument("tuning: '" + key + "' is not a searchable gain");
    }
  }
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (std::find(held.begin(), held.end(), table[i].key) == held.end()) rows.push_back(i);
  }
  return rows;
}
}  // namespace

std::vector<SearchDimension> search_space(const control::ControllerConfig& config,
                                          std::span<const std::string> held) {
  return visit_gains(config, [&](const auto&, const auto& table) {
    std::vector<SearchDimension> space;
    for (const std::size_t i : searched_rows(table, held)) {
      space.push_back({table[i].key, table[i].lower, table[i].upper, table[i].log_scale});
    }
    return space;
  });
}

std::vector<double> point_of(const control::ControllerConfig& config,
                             std::span<const std::string> held) {
  return visit_gains(config, [&](const auto& gains, const auto& table) {
    std::vector<double> point;
    for (const std::size_t i : searched_rows(table, held)) point.push_back(gains.*(table[i].member));
    return point;
  });
}

std::vector<ClampedGain> clamped_start(std::span<const SearchDimension> space,
                                       std::span<const double> start) {
  std::vector<ClampedGain> clamped;
  for (std::size_t j = 0; j < space.size() && j < start.size(); ++j) {
    const double bound = std::clamp(start[j], space[j].lower, space[j].upper);
    if (bound != start[j]) clamped.push_back({space[j].key, start[j], bound});
  }
  return clamped;
}

control::ControllerConfig with_point(const control::ControllerConfig& config,
                                     std::span<const double> point,
                                     std::span<const std::string> held) {
  return visit_gains(config, [&](const auto& gains, const auto& table) {
    const auto rows = searched_rows(table, held);
    if (point.size() != rows.size()) {
      throw std::invalid_argument("tuning: point has the wrong number of gains");
    }
    auto tuned = gains;
    for (std::size_t j = 0; j < rows.size(); ++j) tuned.*(table[rows[j]].member) = point[j];
    return control::ControllerConfig{tuned};
  });
}

std::vector<std::string> held_by_default(const control::ControllerConfig& config) {
  if (std::holds_alternative<control::PidGains>(config)) {
    return {"velocity_feedforward_V_s_per_m", "acceleration_feedforward_V_s2_per_m",
            "predictor_latency_s"};
  }
  if (std::holds_alternative<control::AbcGains>(config) ||
      std::holds_alternative<control::AbsmcDoGains>(config)) {
    return {"predictor_latency_s"};
  }
  return {};
}

std::vector<std::string> held_gains(const control::ControllerConfig& config,
                                    const TuningSettings& settings) {
  return settings.held ? *settings.held : held_by_default(config);
}

TunedController tune(const Experiment& experiment, const control::ControllerConfig& start,
                     const TuningSettings& settings, const RunOptions& options,
                     const TuningProgress& progress) {
  RunOptions quiet = options;
  quiet.record_trace = false;
  const auto held = held_gains(start, settings);
  const auto space = search_space(start, held);
  const auto cost = [&](std::span<const double> point) {
    return tuning_cost(run(experiment, with_point(start, point, held), quiet));
  };
  TunedController tuned;
  const std::vector<double> start_point = point_of(start, held);
  tuned.clamped = clamped_start(space, start_point);
  tuned.search = minimise(space, start_point, cost, settings, progress);
  tuned.start_cost = tuned.search.cost_history.front();  // minimise evaluates the start first
  tuned.gains = with_point(start, tuned.search.best_point, held);
  return tuned;
}

double robust_statistic(std::span<double> costs, RobustStatistic statistic) {
  if (costs.empty()) throw std::invalid_argument("robust_statistic: no costs");
  switch (statistic) {
    case RobustStatistic::kMean: {
      double sum = 0.0;
      for (double c : costs) sum += c;
      return sum / static_cast<double>(costs.size());
    }
    case RobustStatistic::kMax: return *std::max_element(costs.begin(), costs.end());
    case RobustStatistic::kP95: {
      // numpy's default ("linear"): position q (n - 1) between the order statistics.
      std::sort(costs.begin(), costs.end());
      const double position = 0.95 * static_cast<double>(costs.size() - 1);
      const auto below = static_cast<std::size_t>(std::floor(position));
      const std::size_t above = std::min(below + 1, costs.size() - 1);
      const double fraction = position - static_cast<double>(below);
      return costs[below] + fraction * (costs[above] - costs[below]);
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

TunedController tune_robust(std::span<const Experiment> samples,
                            const control::ControllerConfig& start,
                            const RobustTuningSettings& settings, const RunOptions& options,
                            const TuningProgress& progress) {
  if (samples.empty()) throw std::invalid_argument("tune_robust: no sample experiments");
  RunOptions quiet = options;
  quiet.record_trace = false;
  const auto held = held_gains(start, settings.search);
  const auto space = search_space(start, held);
  const BatchOptions threads{.threads = settings.threads};
  const auto cost = [&](std::span<const double> point) {
    const control::ControllerConfig gains = with_point(start, point, held);
    std::vector<double> costs = run_batch(
        samples.size(), 0, [](std::size_t i, SplitMix64&) { return i; },
        [&](std::size_t i) {
          try {
            return tuning_cost(run(samples[i], gains, quiet), settings.cost);
          } catch (const std::invalid_argument&) {  // gains this sample's plant rejects
            return kFailedRunCost_m;
          }
        },
        threads);
    return robust_statistic(costs, settings.statistic);
  };
  TunedController tuned;
  const std::vector<double> start_point = point_of(start, held);
  tuned.clamped = clamped_start(space, start_point);
  tuned.search = minimise(space, start_point, cost, settings.search, progress);
  tuned.start_cost = tuned.search.cost_history.front();
  tuned.gains = with_point(start, tuned.search.best_point, held);
  return tuned;
}

}  // namespace hydrosteer::analysis
