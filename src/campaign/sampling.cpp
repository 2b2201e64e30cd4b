#include "hydrosteer/campaign/sampling.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <string_view>
#include <tuple>
#include <utility>

#include "hydrosteer/analysis/batch.hpp"

namespace hydrosteer::campaign {

// Sampling builds on analysis's seeded generator; the metric columns read analysis's metrics.
using analysis::kSplitMix64Gamma;
using analysis::RunMetrics;
using analysis::run_seed;
using analysis::splitmix64_mix;
using analysis::TrackingMetrics;

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Evaluates c[0] + c[1] r + ... + c[N-1] r^(N-1) (Horner).
template <std::size_t N>
double polynomial(const std::array<double, N>& c, double r) noexcept {
  double sum = c[N - 1];
  for (std::size_t k = N - 1; k-- > 0;) sum = sum * r + c[k];
  return sum;
}

// Wichura (1988), "Algorithm AS 241: The percentage points of the normal distribution",
// Applied Statistics 37(3), 477-484: PPND16, rational approximations of degree 7 accurate to
// about 1e-16 relative, in three regions of p. Coefficients as published (numerator a/c/e,
// denominator b/d/f with leading 1).
constexpr double kCentralSplit = 0.425;          // |p - 0.5| <= 0.425: central region
constexpr double kCentralConstant = 0.180625;    // 0.425^2
constexpr double kTailSplit = 5.0;               // r = sqrt(-log(min(p, 1-p))): r <= 5 or > 5
constexpr double kIntermediateShift = 1.6;
constexpr std::array<double, 8> kA{3.3871328727963666080e0, 1.3314166789178437745e+2,
                                   1.9715909503065514427e+3, 1.3731693765509461125e+4,
                                   4.5921953931549871457e+4, 6.7265770927008700853e+4,
                                   3.3430575583588128105e+4, 2.5090809287301226727e+3};
constexpr std::array<double, 8> kB{1.0,
                                   4.2313330701600911252e+1, 6.8718700749205790830e+2,
                                   5.3941960214247511077e+3, 2.1213794301586595867e+4,
                                   3.9307895800092710610e+4, 2.8729085735721942674e+4,
                                   5.2264952788528545610e+3};
constexpr std::array<double, 8> kC{1.42343711074968357734e0, 4.63033784615654529590e0,
                                   5.76949722146069140550e0, 3.64784832476320460504e0,
                                   1.27045825245236838258e0, 2.41780725177450611770e-1,
                                   2.27238449892691845833e-2, 7.74545014278341407640e-4};
constexpr std::array<double, 8> kD{1.0,
                                   2.05319162663775882187e0, 1.67638483018380384940e0,
                                   6.89767334985100004550e-1, 1.48103976427480074590e-1,
                                   1.51986665636164571966e-2, 5.47593808499534494600e-4,
                                   1.05075007164441684324e-9};
constexpr std::array<double, 8> kE{6.65790464350110377720e0, 5.46378491116411436990e0,
                                   1.78482653991729133580e0, 2.96560571828504891230e-1,
                                   2.65321895265761230930e-2, 1.24266094738807843860e-3,
                                   2.71155556874348757815e-5, 2.01033439929228813265e-7};
constexpr std::array<double, 8> kF{1.0,
                                   5.99832206555887937690e-1, 1.36929880922735805310e-1,
                                   1.48753612908506148525e-2, 7.86869131145613259100e-4,
                                   1.84631831751005468180e-5, 1.42151175831644588870e-7,
                                   2.04426310338993978564e-15};

/// Phi^-1(p) for p in [0, 1] (-inf at 0, +inf at 1). `tail` is min(p, 1 - p) when the caller
/// knows it more exactly than 1 - p rounds to (the upper tail of a truncated normal).
double inverse_normal_cdf(double p, double tail) noexcept {
  const double q = p - 0.5;
  if (std::fabs(q) <= kCentralSplit) {
    const double r = kCentralConstant - q * q;
    return q * polynomial(kA, r) / polynomial(kB, r);
  }
  if (!(tail > 0.0)) return q < 0.0 ? -kInfinity : kInfinity;
  double r = std::sqrt(-std::log(tail));
  double x = 0.0;
  if (r <= kTailSplit) {
    r -= kIntermediateShift;
    x = polynomial(kC, r) / polynomial(kD, r);
  } else {
    r -= kTailSplit;
    x = polynomial(kE, r) / polynomial(kF, r);
  }
  return q < 0.0 ? -x : x;
}

/// Phi(x), the standard normal CDF, accurate in the lower tail (erfc has no cancellation).
double normal_cdf(double x) noexcept { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

double clamp_to(double x, double lower, double upper) noexcept {
  return std::min(std::max(x, lower), upper);
}

/// A standard normal truncated to [alpha, beta] (alpha < beta), at probability u: u is mapped
/// into [Phi(alpha), Phi(beta)] and inverted. An interval in the upper tail is mirrored to the
/// lower one, where Phi has no cancellation (Phi(8) rounds to 1; Phi(-8) = 6.2e-16 does not).
double standard_truncated_normal(double alpha, double beta, double u) noexcept {
  const bool mirrored = alpha > 0.0;
  const double lo = mirrored ? -beta : alpha;
  const double hi = mirrored ? -alpha : beta;
  const double v = mirrored ? 1.0 - u : u;
  const double p_lo = normal_cdf(lo);
  const double p_hi = normal_cdf(hi);
  constexpr double kFarTail = -30.0;  // below: Phi's relative spacing fails, use the exponential
  double z = 0.0;
  if (p_hi > p_lo && hi > kFarTail) {
    const double p = p_lo + v * (p_hi - p_lo);
    z = inverse_normal_cdf(p, p < 0.5 ? p : 1.0 - p);
  } else if (hi <= kFarTail) {
    // Both ends beyond 30 sigma (Phi underflows past 38): there exp(-z^2/2) is, to first order
    // about hi, an exponential of rate |hi| falling away from hi (the end nearer the mean),
    // truncated to the interval; the dropped (z - hi)^2 / 2 is about 1 / (2 hi^2) <= 6e-4 where
    // the mass lies.
    const double rate = -hi;  // hi < 0: the end nearer the mean is hi
    const double width = hi - lo;
    z = hi + std::log1p(-(1.0 - v) * -std::expm1(-rate * width)) / rate;
  } else {
    z = lo + v * (hi - lo);  // an interval so narrow that Phi cannot tell its ends apart
  }
  z = clamp_to(z, lo, hi);
  return mirrored ? -z : z;
}

/// A uniform double in (0, 1) from 64 random bits: 53 bits, offset by half a step.
double unit_open(std::uint64_t bits) noexcept {
  constexpr double kStep = 0x1.0p-53;
  return (static_cast<double>(bits >> 11U) + 0.5) * kStep;
}

// Streams derived from the campaign seed (distinct keys, so no two coincide).
constexpr std::uint64_t kValueStream = 0x5bd1e9955bd1e995ULL;    // Monte Carlo u / LHS jitter
constexpr std::uint64_t kStratumStream = 0x2545f4914f6cdd1dULL;  // LHS permutation keys
constexpr int kFeistelRounds = 6;

/// u of random parameter `parameter` for draw `draw`: independent of every other (draw,
/// parameter) pair, from (seed, draw, parameter) alone.
double draw_unit(std::uint64_t seed, std::size_t draw, std::size_t parameter) noexcept {
  return unit_open(run_seed(run_seed(seed ^ kValueStream, draw), parameter));
}

/// A keyed permutation of [0, n) evaluated at x < n: a balanced Feistel network on the
/// smallest even number of bits covering n, cycle-walked back into [0, n) (the walk ends:
/// x's own cycle returns below n). O(1) memory; a few rounds per call on average (< 4 walks,
/// since the domain is below 4 n).
std::uint64_t keyed_permutation(std::uint64_t x, std::uint64_t n, std::uint64_t key) noexcept {
  if (n <= 1) return 0;
  unsigned half_bits = 1;
  while ((std::uint64_t{1} << (2 * half_bits)) < n) ++half_bits;
  const std::uint64_t mask = (std::uint64_t{1} << half_bits) - 1;
  do {
    std::uint64_t left = x >> half_bits;
    std::uint64_t right = x & mask;
    for (int round = 0; round < kFeistelRounds; ++round) {
      const std::uint64_t f =
          splitmix64_mix((key + static_cast<std::uint64_t>(round + 1) * kSplitMix64Gamma) ^
                         right) &
          mask;
      const std::uint64_t next_right = left ^ f;
      left = right;
      right = next_right;
    }
    x = (left << half_bits) | right;
  } while (x >= n);
  return x;
}

}  // namespace

double quantile(const Distribution& d, double u) noexcept {
  switch (d.kind) {
    case DistributionKind::normal:
      return d.mean + d.std_dev * inverse_normal_cdf(u, u < 0.5 ? u : 1.0 - u);
    case DistributionKind::truncated_normal: {
      const double alpha = (d.lower - d.mean) / d.std_dev;
      const double beta = (d.upper - d.mean) / d.std_dev;
      return clamp_to(d.mean + d.std_dev * standard_truncated_normal(alpha, beta, u), d.lower,
                      d.upper);
    }
    case DistributionKind::uniform:
      return clamp_to(d.lower + u * (d.upper - d.lower), d.lower, d.upper);
    case DistributionKind::log_uniform: {
      const double log_lower = std::log(d.lower);
      return clamp_to(std::exp(log_lower + u * (std::log(d.upper) - log_lower)), d.lower,
                      d.upper);
    }
  }
  return d.mean;
}

std::pair<double, double> support(const Distribution& d) noexcept {
  if (d.kind == DistributionKind::normal) return {-kInfinity, kInfinity};
  return {d.lower, d.upper};
}

std::size_t SamplingPlan::grid_points() const noexcept {
  std::size_t points = 1;
  for (const auto& axis : grid) points *= axis.values.size();
  return points;
}

std::size_t SamplingPlan::sample_count() const noexcept { return grid_points() * draws; }

std::vector<std::string> SamplingPlan::parameter_keys() const {
  std::vector<std::string> keys;
  keys.reserve(grid.size() + random.size());
  for (const auto& axis : grid) keys.push_back(axis.key);
  for (const auto& parameter : random) keys.push_back(parameter.key);
  return keys;
}

void SamplingPlan::sample(std::size_t sample_index, std::span<double> values) const noexcept {
  const std::size_t draw_count = std::max<std::size_t>(draws, 1);
  std::size_t point = sample_index / draw_count;
  const std::size_t draw = sample_index % draw_count;
  // The grid point in mixed radix, the last axis varying fastest.
  for (std::size_t a = grid.size(); a-- > 0;) {
    const std::size_t size = grid[a].values.size();
    if (a < values.size() && size > 0) values[a] = grid[a].values[point % size];
    if (size > 0) point /= size;
  }
  // The random parameters depend on the draw, not the grid point: every grid point sees the
  // same parameter values (common random numbers along a sweep, as across controllers).
  for (std::size_t j = 0; j < random.size(); ++j) {
    const std::size_t slot = grid.size() + j;
    if (slot >= values.size()) break;
    double u = draw_unit(seed, draw, j);
    if (method == SamplingMethod::latin_hypercube) {
      // Draw d of parameter j falls in stratum pi_j(d) of [0, 1) cut into `draws` equal strata,
      // at the uniform position u inside it: one sample per stratum per parameter.
      const std::uint64_t key = run_seed(seed ^ kStratumStream, j);
      const auto stratum = keyed_permutation(draw, draw_count, key);
      u = (static_cast<double>(stratum) + u) / static_cast<double>(draw_count);
      u = std::min(u, std::nextafter(1.0, 0.0));
    }
    values[slot] = quantile(random[j].distribution, u);
  }
}

std::uint64_t SamplingPlan::sample_seed(std::size_t sample_index) const noexcept {
  return run_seed(seed, sample_index);
}

namespace {

/// The window of a run a campaign stores columns for, and the prefix of their names.
struct StoredWindow {
  std::string_view prefix;
  TrackingMetrics RunMetrics::*window;
};
constexpr std::array kStoredWindows{StoredWindow{"whole_run_", &RunMetrics::whole_run},
                                    StoredWindow{"after_transient_", &RunMetrics::after_transient}};

/// Indices (into Describe<TrackingMetrics>'s rows) of the rows stored per run: the kMetric
/// ones (start_s and end_s are the window's bounds, the same for every run).
constexpr auto kStoredRows = [] {
  constexpr auto& rows = fields_of<TrackingMetrics>();
  constexpr std::size_t count = std::apply(
      [](const auto&... row) { return ((row.role == MeasureRole::kMetric ? 1U : 0U) + ...); },
      rows);
  std::array<std::size_t, count> stored{};
  std::size_t next = 0;
  std::size_t index = 0;
  for_each_field<TrackingMetrics>([&](const auto& row) {
    if (row.role == MeasureRole::kMetric) stored[next++] = index;
    ++index;
  });
  return stored;
}();

/// Every column name, "<prefix><key>", laid end to end (string_views into it stay valid).
constexpr std::size_t kNameChars = [] {
  std::size_t chars = 0;
  const auto keys = row_keys(fields_of<TrackingMetrics>());
  for (const auto& window : kStoredWindows) {
    for (const std::size_t row : kStoredRows) chars += window.prefix.size() + keys[row].size();
  }
  return chars;
}();
constexpr auto kNameText = [] {
  std::array<char, kNameChars> text{};
  std::size_t at = 0;
  const auto keys = row_keys(fields_of<TrackingMetrics>());
  for (const auto& window : kStoredWindows) {
    for (const std::size_t row : kStoredRows) {
      for (const char c : window.prefix) text[at++] = c;
      for (const char c : keys[row]) text[at++] = c;
    }
  }
  return text;
}();

/// Column W * (stored rows) + R's value: row kStoredRows[R] of window W, as a double.
template <std::size_t W, std::size_t R>
double stored_value(const RunMetrics& m) noexcept {
  const auto& row = std::get<kStoredRows[R]>(fields_of<TrackingMetrics>());
  return static_cast<double>((m.*(kStoredWindows[W].window)).*(row.member));
}

template <std::size_t W, std::size_t... R>
constexpr void window_columns(std::span<MetricColumn> out, std::size_t& name_at,
                              std::index_sequence<R...>) {
  const auto units = std::apply(
      [](const auto&... row) { return std::array<std::string_view, sizeof...(row)>{row.unit...}; },
      fields_of<TrackingMetrics>());
  const auto keys = row_keys(fields_of<TrackingMetrics>());
  std::size_t c = W * sizeof...(R);
  const auto one = [&](std::size_t row, double (*value)(const RunMetrics&) noexcept) {
    const std::size_t length = kStoredWindows[W].prefix.size() + keys[row].size();
    out[c++] = MetricColumn{std::string_view(kNameText.data() + name_at, length), units[row], value};
    name_at += length;
  };
  (one(kStoredRows[R], &stored_value<W, R>), ...);
}

/// Both windows' columns, in Describe<TrackingMetrics>'s order within each window.
constexpr auto kMetricColumns = [] {
  std::array<MetricColumn, kStoredWindows.size() * kStoredRows.size()> columns{};
  std::size_t name_at = 0;
  const auto rows = std::make_index_sequence<kStoredRows.size()>{};
  window_columns<0>(columns, name_at, rows);
  window_columns<1>(columns, name_at, rows);
  return columns;
}();
static_assert(kStoredWindows.size() == 2, "kMetricColumns fills two windows");

}  // namespace

std::span<const MetricColumn> metric_columns() noexcept { return kMetricColumns; }

}  // namespace hydrosteer::campaign
