// Campaign sampling: the quantiles, the Latin hypercube's strata, the index-only determinism
// and the metric columns (analysis/campaign.hpp).
#include "hydrosteer/campaign/sampling.hpp"

#include "hydrosteer/analysis/batch.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>

#include "support/allocation_counter.hpp"

namespace hydrosteer::campaign {
namespace {

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

Distribution standard_normal() {
  return {.kind = DistributionKind::normal, .mean = 0.0, .std_dev = 1.0};
}

TEST(Quantile, NormalMatchesKnownPercentagePoints) {
  // Reference values: mpmath at 40 digits (findroot of ncdf), equal to scipy.special.ndtri.
  const Distribution n = standard_normal();
  EXPECT_NEAR(quantile(n, 0.975), 1.959963984540054, 2e-15);
  EXPECT_NEAR(quantile(n, 0.025), -1.959963984540054, 2e-15);
  EXPECT_EQ(quantile(n, 0.5), 0.0);
  EXPECT_NEAR(quantile(n, 0.3), -0.5244005127080409, 1e-15);
  EXPECT_NEAR(quantile(n, 1e-10), -6.361340902404056, 6.4e-15);
  EXPECT_NEAR(quantile(n, 1e-20), -9.262340089798409, 1e-14);
  EXPECT_NEAR(quantile(n, 1e-300), -37.0470962993612, 4e-14);
  EXPECT_NEAR(quantile(n, 0.999), 3.090232306167813, 4e-15);
  const Distribution shifted{.kind = DistributionKind::normal, .mean = 100.0, .std_dev = 2.0};
  EXPECT_NEAR(quantile(shifted, 0.975), 100.0 + 2.0 * 1.959963984540054, 1e-13);
}

TEST(Quantile, NormalInvertsTheCdfToFullPrecisionOverTheWholeRange) {
  // Phi(quantile(u)) == u through an independent Phi (erfc, no cancellation in the lower half),
  // from the centre down to 1e-300. A relative error r of x moves Phi by about x^2 r relative in
  // the tail (Phi'/Phi ~ |x|), so the check is on r: a few units of 2^-53.
  const Distribution n = standard_normal();
  double worst = 0.0;
  for (double u = 0.5; u > 1e-300; u *= 0.73) {
    const double x = quantile(n, u);
    worst = std::max(worst, std::fabs(normal_cdf(x) - u) / u / std::max(1.0, x * x));
  }
  EXPECT_LT(worst, 8.0 * 0x1.0p-53);
  // Symmetry: the upper half mirrors the lower one.
  for (const double u : {1e-3, 0.01, 0.1, 0.2, 0.4}) {
    EXPECT_NEAR(quantile(n, 1.0 - u), -quantile(n, u), 1e-14 * (1.0 + std::fabs(quantile(n, u))));
  }
}

TEST(Quantile, TruncatedNormalStaysInItsBoundsAndIsExactInsideThem) {
  const Distribution central{.kind = DistributionKind::truncated_normal, .mean = 0.0,
                             .std_dev = 1.0, .lower = -1.0, .upper = 2.0};
  const double p_lo = normal_cdf(-1.0);
  const double p_hi = normal_cdf(2.0);
  for (double u = 0.01; u < 1.0; u += 0.01) {
    const double x = quantile(central, u);
    ASSERT_GE(x, -1.0);
    ASSERT_LE(x, 2.0);
    EXPECT_NEAR((normal_cdf(x) - p_lo) / (p_hi - p_lo), u, 1e-13) << u;
  }
  // Far in the upper tail (10 to 12 sigma: Phi rounds to 1 there), and beyond 38 sigma, where
  // Phi underflows: still in bounds, monotone, and the median where the tail's mass is.
  for (const auto& [lower, upper] : {std::pair{10.0, 12.0}, std::pair{-12.0, -10.0},
                                     std::pair{40.0, 41.0}, std::pair{-41.0, -40.0}}) {
    const Distribution tail{.kind = DistributionKind::truncated_normal, .mean = 0.0,
                            .std_dev = 1.0, .lower = lower, .upper = upper};
    double previous = -std::numeric_limits<double>::infinity();
    for (const double u : {1e-12, 1e-6, 0.1, 0.5, 0.9, 1.0 - 1e-6, 1.0 - 1e-12}) {
      const double x = quantile(tail, u);
      ASSERT_TRUE(x >= lower && x <= upper) << lower << " " << u << " " << x;
      ASSERT_GT(x, previous) << lower << " " << u;
      previous = x;
    }
    // Mass concentrates at the end nearer the mean, within about 1/|end| of it: the median of
    // an exponential of rate |a| is ln 2 / |a| from that end.
    const double near_end = lower > 0.0 ? lower : upper;
    EXPECT_NEAR(std::fabs(quantile(tail, 0.5) - near_end), std::log(2.0) / std::fabs(near_end),
                0.02 / std::fabs(near_end))
        << lower;
  }
  const Distribution narrow{.kind = DistributionKind::truncated_normal, .mean = 1.0e5,
                            .std_dev = 1.0e3, .lower = 0.8e5, .upper = 1.2e5};
  EXPECT_NEAR(quantile(narrow, 0.5), 1.0e5, 1e-9);
}

TEST(Quantile, UniformAndLogUniform) {
  const Distribution u{.kind = DistributionKind::uniform, .lower = 80.0, .upper = 120.0};
  EXPECT_DOUBLE_EQ(quantile(u, 0.25), 90.0);
  EXPECT_GE(quantile(u, 1e-300), 80.0);
  EXPECT_LE(quantile(u, std::nextafter(1.0, 0.0)), 120.0);
  const Distribution lu{.kind = DistributionKind::log_uniform, .lower = 50.0, .upper = 600.0};
  EXPECT_NEAR(quantile(lu, 0.5), std::sqrt(50.0 * 600.0), 1e-10);
  EXPECT_NEAR(quantile(lu, 0.25), 50.0 * std::pow(12.0, 0.25), 1e-10);
  EXPECT_LE(quantile(lu, std::nextafter(1.0, 0.0)), 600.0);
  EXPECT_GE(quantile(lu, 1e-300), 50.0);
}

TEST(Support, IsTheClosureOfTheValues) {
  const auto [lo, hi] = support(standard_normal());
  EXPECT_TRUE(std::isinf(lo) && lo < 0.0 && std::isinf(hi) && hi > 0.0);
  const Distribution t{.kind = DistributionKind::truncated_normal, .mean = 1.0, .std_dev = 1.0,
                       .lower = 0.5, .upper = 3.0};
  EXPECT_EQ(support(t), (std::pair{0.5, 3.0}));
}

SamplingPlan three_parameter_plan(SamplingMethod method, std::size_t draws) {
  SamplingPlan plan;
  plan.method = method;
  plan.seed = 20260512;
  plan.draws = draws;
  plan.random = {
      {"a", {.kind = DistributionKind::uniform, .lower = 0.0, .upper = 1.0}},
      {"b", {.kind = DistributionKind::uniform, .lower = -2.0, .upper = 3.0}},
      {"c", {.kind = DistributionKind::log_uniform, .lower = 1.0, .upper = 1000.0}},
  };
  return plan;
}

TEST(SamplingPlan, LatinHypercubePutsOneSamplePerStratumPerParameter) {
  for (const std::size_t draws : {1u, 2u, 7u, 64u, 1000u, 4097u}) {
    const SamplingPlan plan = three_parameter_plan(SamplingMethod::latin_hypercube, draws);
    std::vector<std::vector<int>> hits(3, std::vector<int>(draws, 0));
    std::vector<double> v(3);
    for (std::size_t i = 0; i < plan.sample_count(); ++i) {
      plan.sample(i, v);
      // Back to u per parameter (uniform, uniform, log-uniform), then to its stratum.
      const double u[3] = {v[0], (v[1] + 2.0) / 5.0, std::log(v[2]) / std::log(1000.0)};
      for (int j = 0; j < 3; ++j) {
        const auto stratum = static_cast<std::size_t>(std::floor(u[j] * static_cast<double>(draws)));
        ASSERT_LT(stratum, draws);
        ++hits[j][stratum];
      }
    }
    for (int j = 0; j < 3; ++j) {
      EXPECT_TRUE(std::all_of(hits[j].begin(), hits[j].end(), [](int h) { return h == 1; }))
          << "draws " << draws << ", parameter " << j;
    }
  }
}

TEST(SamplingPlan, LatinHypercubeStrataAreShuffledIndependentlyPerParameter) {
  // Not the identity and not the same permutation for two parameters (else a and b would be
  // perfectly rank-correlated).
  const SamplingPlan plan = three_parameter_plan(SamplingMethod::latin_hypercube, 200);
  std::vector<double> v(3);
  int a_in_order = 0;
  int same_stratum = 0;
  double previous = -1.0;
  for (std::size_t i = 0; i < 200; ++i) {
    plan.sample(i, v);
    a_in_order += v[0] > previous ? 1 : 0;
    previous = v[0];
    same_stratum += std::floor(v[0] * 200) == std::floor((v[1] + 2.0) / 5.0 * 200) ? 1 : 0;
  }
  EXPECT_LT(a_in_order, 150);
  EXPECT_LT(same_stratum, 10);
}

TEST(SamplingPlan, SampleDependsOnlyOnSeedAndIndexWhateverTheOrder) {
  for (const auto method : {SamplingMethod::monte_carlo, SamplingMethod::latin_hypercube}) {
    SamplingPlan plan = three_parameter_plan(method, 50);
    plan.grid = {{"g", {1.0, 2.0, 3.0}}};
    const std::size_t n = plan.sample_count();
    ASSERT_EQ(n, 150u);
    std::vector<std::vector<double>> in_order(n, std::vector<double>(4));
    for (std::size_t i = 0; i < n; ++i) plan.sample(i, in_order[i]);
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), std::mt19937_64(3));
    const SamplingPlan copy = plan;  // another object (another rank) with the same plan
    std::vector<double> v(4);
    for (const std::size_t i : order) {
      copy.sample(i, v);
      ASSERT_EQ(v, in_order[i]) << i;
      EXPECT_EQ(copy.sample_seed(i), plan.sample_seed(i));
    }
    SamplingPlan other = plan;
    other.seed = plan.seed + 1;
    other.sample(7, v);
    EXPECT_NE(v[1], in_order[7][1]);
  }
}

TEST(SamplingPlan, GridIndexingFirstAxisSlowestAndDrawsShareParametersAcrossPoints) {
  SamplingPlan plan = three_parameter_plan(SamplingMethod::monte_carlo, 4);
  plan.grid = {{"x", {10.0, 20.0}}, {"y", {1.0, 2.0, 3.0}}};
  EXPECT_EQ(plan.grid_points(), 6u);
  EXPECT_EQ(plan.sample_count(), 24u);
  EXPECT_EQ(plan.parameter_keys(), (std::vector<std::string>{"x", "y", "a", "b", "c"}));
  std::vector<double> v(5);
  std::vector<double> first(5);
  plan.sample(0 * 4 + 1, first);
  for (std::size_t point = 0; point < 6; ++point) {
    plan.sample(point * 4 + 1, v);  // draw 1 of grid point `point`
    EXPECT_EQ(v[0], point < 3 ? 10.0 : 20.0);
    EXPECT_EQ(v[1], 1.0 + static_cast<double>(point % 3));
    EXPECT_EQ(v[2], first[2]);  // the same draw at every grid point (common random numbers)
    EXPECT_EQ(v[4], first[4]);
  }
  EXPECT_NE(plan.sample_seed(1), plan.sample_seed(5));  // noise differs per sample
  EXPECT_EQ(plan.sample_seed(5), analysis::run_seed(plan.seed, 5));
}

TEST(SamplingPlan, MonteCarloDrawsAreUniformInDistribution) {
  // 20000 draws of U(0, 1): each decile holds 10 % within 4 standard errors.
  const SamplingPlan plan = three_parameter_plan(SamplingMethod::monte_carlo, 20000);
  std::vector<int> deciles(10, 0);
  std::vector<double> v(3);
  for (std::size_t i = 0; i < plan.sample_count(); ++i) {
    plan.sample(i, v);
    ++deciles[static_cast<std::size_t>(v[0] * 10.0)];
  }
  const double se = std::sqrt(20000 * 0.1 * 0.9);
  for (const int d : deciles) EXPECT_NEAR(d, 2000.0, 4.0 * se);
}

TEST(SamplingPlan, SampleAllocatesNothing) {
  SamplingPlan plan = three_parameter_plan(SamplingMethod::latin_hypercube, 1000);
  plan.grid = {{"g", {1.0, 2.0}}};
  std::vector<double> v(4);
  const testing::AllocationScope counter;
  for (std::size_t i = 0; i < plan.sample_count(); ++i) plan.sample(i, v);
  EXPECT_EQ(counter.allocations(), 0u);
}

TEST(MetricColumns, EveryTrackingMetricOfBothWindowsOnceWithUnits) {
  const auto columns = metric_columns();
  // TrackingMetrics: samples and 10 reals besides start_s / end_s, for each of two windows.
  ASSERT_EQ(columns.size(), 22u);
  std::set<std::string_view> names;
  analysis::RunMetrics m;
  m.whole_run.samples = 6001;
  m.whole_run.rmse_m = 1.5e-3;
  m.after_transient.saturated_fraction = 0.25;
  m.after_transient.iae_m_s = 2.0e-3;
  for (const auto& c : columns) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    EXPECT_FALSE(c.unit.empty()) << c.name;
    EXPECT_TRUE(c.name.starts_with("whole_run_") || c.name.starts_with("after_transient_"));
    EXPECT_EQ(c.name.find("start_s"), std::string_view::npos);
  }
  const auto value = [&](std::string_view name) {
    for (const auto& c : columns) {
      if (c.name == name) return c.value(m);
    }
    return -1.0;
  };
  EXPECT_EQ(value("whole_run_samples"), 6001.0);
  EXPECT_EQ(value("whole_run_rmse_m"), 1.5e-3);
  EXPECT_EQ(value("after_transient_saturated_fraction"), 0.25);
  EXPECT_EQ(value("after_transient_iae_m_s"), 2.0e-3);
  EXPECT_TRUE(std::isnan(value("after_transient_rmse_m")));
}

// The columns are Describe<TrackingMetrics>'s kMetric rows, window by window, in row order,
// each with its row's unit, each reading its own field (every field set to a distinct value).
TEST(MetricColumns, AreTheMetricRowsOfTrackingMetricsInRowOrder) {
  analysis::RunMetrics m;
  double next = 1.0;
  for (analysis::TrackingMetrics* window : {&m.whole_run, &m.after_transient}) {
    for_each_field<analysis::TrackingMetrics>([&](const auto& row) {
      using T = std::decay_t<decltype(window->*(row.member))>;
      window->*(row.member) = static_cast<T>(next);
      next += 1.0;
    });
  }
  const auto columns = metric_columns();
  std::size_t c = 0;
  next = 1.0;
  for (const std::string_view prefix : {"whole_run_", "after_transient_"}) {
    for_each_field<analysis::TrackingMetrics>([&](const auto& row) {
      const double expected = next;
      next += 1.0;
      if (row.role != MeasureRole::kMetric) return;
      ASSERT_LT(c, columns.size());
      EXPECT_EQ(columns[c].name, std::string(prefix) + std::string(row.key));
      EXPECT_EQ(columns[c].unit, row.unit) << columns[c].name;
      EXPECT_EQ(columns[c].value(m), expected) << columns[c].name;
      ++c;
    });
  }
  EXPECT_EQ(c, columns.size());
}

}  // namespace
}  // namespace hydrosteer::campaign
