// H1 and coherence against a known discrete system driven by white noise: the estimate lies
// on the system's exact frequency response, and the coherence is the signal-to-noise ratio's
// gamma^2 = |H|^2 S_uu / (|H|^2 S_uu + S_nn).
#include "hydrosteer/analysis/spectral_estimate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <iostream>
#include <numbers>
#include <random>
#include <vector>

namespace hydrosteer::analysis {
namespace {

constexpr double kT = 1e-3;
constexpr double kA = 0.95, kB = 0.05;  // y_k = a y_k-1 + b u_k: unit DC gain, 8.2 Hz corner

std::complex<double> exact(double f) {
  return kB / (1.0 - kA * std::polar(1.0, -2.0 * std::numbers::pi * f * kT));
}

struct Record {
  std::vector<double> u, y;
};

Record simulate(std::size_t n, double noise_std, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> white(0.0, 1.0), noise(0.0, noise_std);
  Record r;
  double state = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double u = white(rng);
    state = kA * state + kB * u;
    r.u.push_back(u);
    r.y.push_back(state + (noise_std > 0.0 ? noise(rng) : 0.0));
  }
  return r;
}

TEST(SpectralEstimate, H1OfANoiseFreeFirstOrderSystemIsItsFrequencyResponse) {
  const Record r = simulate(1 << 16, 0.0, 3);
  const SpectralEstimate e = estimate_h1(r.u, r.y, kT);
  EXPECT_EQ(e.segment_samples, 8192);  // the largest with 8 half-overlapping segments
  EXPECT_GE(e.segments, 8);
  double worst = 0.0, worst_coherence = 1.0;
  for (const auto& p : e.points) {
    if (p.frequency_Hz > 200.0) break;
    worst = std::max(worst, std::abs(p.response / exact(p.frequency_Hz) - 1.0));
    worst_coherence = std::min(worst_coherence, p.coherence);
  }
  std::cout << "largest relative error 0-200 Hz " << worst << ", lowest coherence "
            << worst_coherence << "\n";
  // What remains is leakage at the segments' edges: the output inside a segment owes a little
  // to input before it (the system's 20 ms memory in 8.2 s segments); measured 0.57 % and
  // coherence 0.9987 at worst.
  EXPECT_LT(worst, 0.01);
  EXPECT_GT(worst_coherence, 0.995);
}

TEST(SpectralEstimate, CoherenceIsTheSignalToNoiseRatioAndH1StaysUnbiased) {
  constexpr double kNoise = 0.05;
  const Record r = simulate(1 << 17, kNoise, 11);
  const SpectralEstimate e = estimate_h1(r.u, r.y, kT);
  // Average over 1 Hz wide bands: the estimates scatter bin by bin with 1/sqrt(segments).
  for (const double centre : {2.0, 10.0, 40.0}) {
    double coherence = 0.0, ratio = 0.0;
    int count = 0;
    for (const auto& p : e.points) {
      if (std::abs(p.frequency_Hz - centre) > 0.5) continue;
      coherence += p.coherence;
      ratio += std::abs(p.response / exact(p.frequency_Hz));
      ++count;
    }
    coherence /= count;
    ratio /= count;
    const double signal = std::norm(exact(centre));  // S_uu = 1 (white, unit variance)
    const double expected = signal / (signal + kNoise * kNoise);
    std::cout << centre << " Hz: coherence " << coherence << " (expected " << expected
              << "), |H1/H| " << ratio << "\n";
    EXPECT_NEAR(coherence, expected, 0.03 + 0.1 * (1.0 - expected));
    EXPECT_NEAR(ratio, 1.0, 0.05);
  }
}

TEST(SpectralEstimate, BadRecordsAreRefusedWithWhatIsWrong) {
  std::vector<double> u(1000, 1.0), y(999, 0.0);
  EXPECT_THROW((void)estimate_h1(u, y, kT), std::invalid_argument);
  y.push_back(0.0);
  EXPECT_THROW((void)estimate_h1(std::vector<double>(300, 1.0), std::vector<double>(300, 1.0), kT),
               std::invalid_argument);  // fewer than 2 segments of 256
  u[10] = std::nan("");
  EXPECT_THROW((void)estimate_h1(u, y, kT), std::invalid_argument);
  const std::vector<double> t{0.0, 0.001, 0.002, 0.0035, 0.004};
  try {
    (void)uniform_sample_period(t);
    FAIL() << "an irregular time column was accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("row 3"), std::string::npos) << error.what();
  }
  EXPECT_DOUBLE_EQ(uniform_sample_period(std::vector<double>{0.0, 0.001, 0.002, 0.003}), 0.001);
}

}  // namespace
}  // namespace hydrosteer::analysis
