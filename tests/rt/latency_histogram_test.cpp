#include "hydrosteer/rt/latency_histogram.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "support/allocation_counter.hpp"

namespace hydrosteer::rt {
namespace {

double exact_quantile(std::vector<std::int64_t> v, double q) {
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return static_cast<double>(v[std::max<std::size_t>(rank, 1) - 1]);
}

TEST(LatencyHistogram, PercentilesWithinHalfAPercentOfTheExactOnes) {
  std::mt19937_64 rng(3);
  std::lognormal_distribution<double> latency(std::log(40000.0), 1.0);  // ~40 us, long tail
  std::vector<std::int64_t> samples;
  LatencyHistogram h;
  for (int i = 0; i < 200000; ++i) {
    const auto ns = static_cast<std::int64_t>(latency(rng));
    samples.push_back(ns);
    h.add(ns);
  }
  for (const double q : {0.5, 0.99, 0.999}) {
    const double exact = exact_quantile(samples, q);
    EXPECT_NEAR(h.quantile_ns(q), exact, 0.005 * exact) << "q = " << q;
  }
  EXPECT_EQ(h.max_ns(), *std::max_element(samples.begin(), samples.end()));
  EXPECT_EQ(h.count(), samples.size());
}

TEST(LatencyHistogram, SmallValuesAreExactAndAddAllocatesNothing) {
  LatencyHistogram h;
  hydrosteer::testing::AllocationScope scope;
  for (int i = 0; i < 100; ++i) h.add(i);
  h.add(-5);  // a clock step counts as 0
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(h.quantile_ns(0.5), 49.0);
  EXPECT_EQ(h.quantile_ns(0.0), 0.0);
  const Percentiles p = h.percentiles();
  EXPECT_DOUBLE_EQ(p.max_us, 0.099);
}

TEST(LatencyHistogram, BucketsAreMonotonicAndCoverTheirMidpoints) {
  std::size_t previous = 0;
  for (std::uint64_t v = 1; v < (std::uint64_t{1} << 36); v = v * 9 / 8 + 1) {
    const std::size_t b = LatencyHistogram::bucket_of(v);
    EXPECT_GE(b, previous);
    previous = b;
    EXPECT_NEAR(LatencyHistogram::bucket_midpoint_ns(b), static_cast<double>(v),
                0.004 * static_cast<double>(v) + 0.5);
  }
}

}  // namespace
}  // namespace hydrosteer::rt
