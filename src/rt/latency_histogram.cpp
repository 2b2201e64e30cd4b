#include "hydrosteer/rt/latency_histogram.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace hydrosteer::rt {

namespace {
constexpr std::size_t kLinearBuckets = std::size_t{1} << LatencyHistogram::kLinearBits;
constexpr std::size_t kPerOctave = std::size_t{1} << LatencyHistogram::kSubBucketBits;
constexpr std::size_t kBucketCount =
    kLinearBuckets +
    kPerOctave * static_cast<std::size_t>(LatencyHistogram::kMaxOctave - LatencyHistogram::kLinearBits + 1);
}  // namespace

LatencyHistogram::LatencyHistogram() : buckets_(kBucketCount, 0) {}

std::size_t LatencyHistogram::bucket_of(std::uint64_t value_ns) noexcept {
  if (value_ns < kLinearBuckets) return static_cast<std::size_t>(value_ns);
  const int octave = static_cast<int>(std::bit_width(value_ns)) - 1;  // >= kLinearBits
  const int shift = octave - kSubBucketBits;        // value >> shift in [128, 256)
  const std::size_t within = static_cast<std::size_t>(value_ns >> shift) - kPerOctave;
  const std::size_t bucket =
      kLinearBuckets + static_cast<std::size_t>(octave - kLinearBits) * kPerOctave + within;
  return std::min(bucket, kBucketCount - 1);
}

double LatencyHistogram::bucket_midpoint_ns(std::size_t bucket) noexcept {
  if (bucket < kLinearBuckets) return static_cast<double>(bucket);
  const std::size_t offset = bucket - kLinearBuckets;
  const int octave = static_cast<int>(offset / kPerOctave) + kLinearBits;
  const int shift = octave - kSubBucketBits;
  const double lower = std::ldexp(static_cast<double>(kPerOctave + offset % kPerOctave), shift);
  return lower + 0.5 * std::ldexp(1.0, shift) - 0.5;  // midpoint of [lower, lower + 2^shift)
}

void LatencyHistogram::add(std::int64_t duration_ns) noexcept {
  const std::int64_t value = std::max<std::int64_t>(duration_ns, 0);
  ++buckets_[bucket_of(static_cast<std::uint64_t>(value))];
  ++count_;
  max_ns_ = std::max(max_ns_, value);
}

void LatencyHistogram::clear() noexcept {
  std::fill(buckets_.begin(), buckets_.end(), 0);
  count_ = 0;
  max_ns_ = 0;
}

double LatencyHistogram::quantile_ns(double q) const noexcept {
  if (count_ == 0) return 0.0;
  // Rank of the sample: the smallest r with r >= q * count (1-based), as "nearest rank".
  const double wanted = std::clamp(q, 0.0, 1.0) * static_cast<double>(count_);
  const auto rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(wanted)));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < buckets_.size(); ++b) {
    seen += buckets_[b];
    if (seen >= rank) return std::min(bucket_midpoint_ns(b), static_cast<double>(max_ns_));
  }
  return static_cast<double>(max_ns_);
}

Percentiles LatencyHistogram::percentiles() const noexcept {
  constexpr double kNsPerUs = 1.0e3;
  return {quantile_ns(0.50) / kNsPerUs, quantile_ns(0.99) / kNsPerUs, quantile_ns(0.999) / kNsPerUs,
          static_cast<double>(max_ns_) / kNsPerUs, count_};
}

}  // namespace hydrosteer::rt
