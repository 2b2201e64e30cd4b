#pragma once
/// \file
/// Percentiles of durations without storing every sample: a log-linear histogram over
/// nanoseconds (1 ns buckets below 256 ns, then 128 buckets per octave, so a reported
/// percentile is within 0.4 % of the true sample value; the maximum is exact). Memory is fixed
/// at construction; `add` is noexcept, allocation-free and O(1). Values up to 2^40 ns (18 min)
/// have their own bucket; longer ones fall in the last bucket (the maximum stays exact).

#include <array>
#include <cstdint>
#include <vector>

namespace hydrosteer::rt {

/// p50 / p99 / p99.9 / max in microseconds, as reported in rt_stats.json.
struct Percentiles {
  double p50_us = 0.0;
  double p99_us = 0.0;
  double p999_us = 0.0;
  double max_us = 0.0;
  std::uint64_t count = 0;
};

class LatencyHistogram {
 public:
  LatencyHistogram();

  /// Negative durations (a clock step) count as 0.
  void add(std::int64_t duration_ns) noexcept;
  void clear() noexcept;

  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::int64_t max_ns() const noexcept { return max_ns_; }
  /// The value below which a fraction `q` in [0, 1] of the samples lie (bucket midpoint,
  /// clipped to the exact maximum); 0 when empty.
  [[nodiscard]] double quantile_ns(double q) const noexcept;
  [[nodiscard]] Percentiles percentiles() const noexcept;

  static constexpr int kLinearBits = 8;    ///< exact below 2^8 ns
  static constexpr int kSubBucketBits = 7; ///< 128 buckets per octave above
  static constexpr int kMaxOctave = 40;    ///< up to 2^40 ns

  [[nodiscard]] static std::size_t bucket_of(std::uint64_t value_ns) noexcept;
  [[nodiscard]] static double bucket_midpoint_ns(std::size_t bucket) noexcept;

 private:
  std::vector<std::uint64_t> buckets_;
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};

}  // namespace hydrosteer::rt
