#include "hydrosteer/analysis/spectral_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "fft.hpp"

namespace hydrosteer::analysis {

namespace {

constexpr int kMinSegment = 256;

/// x minus its least-squares line, times the Hann window.
void detrend_and_window(std::span<const double> x, std::span<const double> window,
                        std::vector<double>& out) {
  const std::size_t n = x.size();
  const double mean_index = 0.5 * static_cast<double>(n - 1);
  double mean = 0.0;
  for (const double v : x) mean += v;
  mean /= static_cast<double>(n);
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = static_cast<double>(i) - mean_index;
    sxy += d * (x[i] - mean);
    sxx += d * d;
  }
  const double slope = sxy / sxx;
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = (x[i] - mean - slope * (static_cast<double>(i) - mean_index)) * window[i];
  }
}

}  // namespace

double uniform_sample_period(std::span<const double> time_s) {
  if (time_s.size() < 2) throw std::invalid_argument("the time column has fewer than 2 rows");
  const double step = (time_s.back() - time_s.front()) / static_cast<double>(time_s.size() - 1);
  if (!(step > 0.0)) throw std::invalid_argument("the time column does not increase");
  for (std::size_t i = 1; i < time_s.size(); ++i) {
    const double expected = time_s.front() + static_cast<double>(i) * step;
    if (!(std::abs(time_s[i] - expected) <= 1e-6 * step * static_cast<double>(i) + 1e-3 * step)) {
      throw std::invalid_argument(fmt::format(
          "row {}: time {} s is off the uniform grid of {} s steps (expected {} s): the "
          "estimator needs uniformly sampled data",
          i, time_s[i], step, expected));
    }
  }
  return step;
}

SpectralEstimate estimate_h1(std::span<const double> input, std::span<const double> output,
                             double sample_period_s, const SpectralSettings& settings) {
  if (input.size() != output.size()) {
    throw std::invalid_argument("estimate_h1: input and output lengths differ");
  }
  if (!(sample_period_s > 0.0)) throw std::invalid_argument("estimate_h1: sample period <= 0");
  if (!(settings.overlap >= 0.0 && settings.overlap <= 0.9)) {
    throw std::invalid_argument("estimate_h1: overlap must lie in [0, 0.9]");
  }
  for (std::size_t i = 0; i < input.size(); ++i) {
    if (!std::isfinite(input[i]) || !std::isfinite(output[i])) {
      throw std::invalid_argument(fmt::format("estimate_h1: sample {} is not finite", i));
    }
  }
  const std::size_t n = input.size();
  std::size_t length = static_cast<std::size_t>(settings.segment_samples);
  if (length == 0) {
    // The largest power of two that leaves at least 8 half-overlapping segments.
    length = kMinSegment;
    while (2 * length * 9 / 2 <= n) length *= 2;
  }
  if (length < kMinSegment || (length & (length - 1)) != 0) {
    throw std::invalid_argument("estimate_h1: the segment length must be a power of two >= 256");
  }
  const auto hop = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::llround(static_cast<double>(length) * (1.0 - settings.overlap))));
  if (n < length + hop) {
    throw std::invalid_argument(fmt::format(
        "estimate_h1: {} samples give fewer than 2 segments of {} (a longer record or a shorter "
        "segment)",
        n, length));
  }
  std::vector<double> window(length);
  for (std::size_t i = 0; i < length; ++i) {
    window[i] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) /
                                     static_cast<double>(length));
  }
  const std::size_t bins = length / 2 + 1;
  std::vector<double> suu(bins, 0.0), syy(bins, 0.0);
  std::vector<std::complex<double>> suy(bins, {0.0, 0.0});
  detail::RealDft transform(length);
  std::vector<double> segment;
  std::vector<std::complex<double>> u, y;
  SpectralEstimate out;
  out.sample_period_s = sample_period_s;
  out.segment_samples = static_cast<int>(length);
  for (std::size_t start = 0; start + length <= n; start += hop) {
    detrend_and_window(input.subspan(start, length), window, segment);
    transform.execute(segment, u);
    detrend_and_window(output.subspan(start, length), window, segment);
    transform.execute(segment, y);
    for (std::size_t k = 0; k < bins; ++k) {
      suu[k] += std::norm(u[k]);
      syy[k] += std::norm(y[k]);
      suy[k] += std::conj(u[k]) * y[k];
    }
    ++out.segments;
  }
  out.resolution_Hz = 1.0 / (static_cast<double>(length) * sample_period_s);
  const double top = settings.to_Hz > 0.0 ? settings.to_Hz : 0.5 / sample_period_s;
  const double largest = *std::max_element(suu.begin() + 1, suu.end());
  for (std::size_t k = 1; k < bins; ++k) {
    const double f = static_cast<double>(k) * out.resolution_Hz;
    if (f < settings.from_Hz || f > top) continue;
    ResponsePoint p;
    p.frequency_Hz = f;
    if (suu[k] > 0.0) {
      p.response = suy[k] / suu[k];
      p.coherence = syy[k] > 0.0 ? std::norm(suy[k]) / (suu[k] * syy[k]) : 0.0;
    }
    // Amplitude of a sine on bin k: |U_k| = a L / 4 with the Hann window (its sum is L / 2).
    const double to_amplitude = 4.0 / static_cast<double>(length);
    p.input_amplitude = to_amplitude * std::sqrt(suu[k] / static_cast<double>(out.segments));
    p.output_amplitude = to_amplitude * std::sqrt(syy[k] / static_cast<double>(out.segments));
    p.settled = suu[k] >= settings.excited_fraction * largest;
    p.blocks = out.segments;
    if (p.settled || !settings.excited_only) out.points.push_back(p);
  }
  return out;
}

}  // namespace hydrosteer::analysis
