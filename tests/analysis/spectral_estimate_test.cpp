// H1 and coherence against a known discrete system driven by white noise: the estimate lies
// on the system's exact frequency response, and the coherence is the signal-to-noise ratio's
// gamma^2 = |H|^2 S_uu / (|H|^2 S_uu + S_nn).
#include "hydrosteer/analysis/spectral_estimate.hpp"

#include "hydrosteer/analysis/frequency_response.hpp"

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

// A multisine whose lines lie between bins (as rig A's do) through the first-order system:
// Hann leakage spreads each line over its neighbour bins, the line amplitudes are read back
// (input_amplitude), and compare_with_log takes one bin per line, so the exact response lies
// over the estimate within 0.05 dB and 1 deg (the model is read at the bin, up to half a bin,
// 0.12 Hz, from the line: at 1.37 Hz the phase falls by 7 deg/Hz, 0.85 deg in half a bin;
// measured 0.63 deg), while a model with twice the corner frequency does not.
TEST(SpectralEstimate, ModelOverALogIsComparedAtTheMultisinesLines) {
  const std::vector<double> lines_Hz{1.37, 3.1, 7.3, 17.0, 41.0};
  const std::size_t n = 30000;
  std::vector<double> u(n), y(n);
  double state = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * kT;
    u[k] = 0.0;
    for (std::size_t i = 0; i < lines_Hz.size(); ++i) {
      u[k] += std::sin(2.0 * std::numbers::pi * lines_Hz[i] * t + static_cast<double>(i));
    }
    state = kA * state + kB * u[k];
    y[k] = state;
  }
  const SpectralEstimate e = estimate_h1(u, y, kT);
  ResponseCurve log;
  log.points = e.points;
  finish_points(log.points, 1.0);
  int bins_near_a_line = 0;
  for (const auto& p : log.points) {
    for (const double f : lines_Hz) {
      if (std::abs(p.frequency_Hz - f) < 0.5 * e.resolution_Hz) {
        ++bins_near_a_line;
        EXPECT_NEAR(p.input_amplitude, 1.0, 0.2) << f;  // Hann scalloping: at most 1.42 dB
      }
    }
  }
  EXPECT_EQ(bins_near_a_line, 5);
  const auto model = [&](double pole) {
    ResponseCurve c;
    for (const double f : log_frequencies(0.5, 100.0, 400)) {
      ResponsePoint p;
      p.frequency_Hz = f;
      p.response = (1.0 - pole) / (1.0 - pole * std::polar(1.0, -2.0 * std::numbers::pi * f * kT));
      c.points.push_back(p);
    }
    finish_points(c.points, 1.0);
    return c;
  };
  const LogAgreement exact_model = compare_with_log(log, model(kA));
  const LogAgreement faster = compare_with_log(log, model(1.0 - 2.0 * (1.0 - kA)));
  std::cout << e.points.size() << " excited bins, " << exact_model.lines << " lines from "
            << exact_model.from_Hz << " to " << exact_model.to_Hz << " Hz: exact model "
            << exact_model.max_gain_difference_dB << " dB, " << exact_model.max_phase_difference_deg
            << " deg; twice the corner " << faster.max_gain_difference_dB << " dB, "
            << faster.max_phase_difference_deg << " deg\n";
  EXPECT_GT(e.points.size(), lines_Hz.size());  // the leakage bins are excited too
  EXPECT_EQ(exact_model.lines, 5);
  EXPECT_LT(exact_model.max_gain_difference_dB, 0.05);
  EXPECT_LT(exact_model.max_phase_difference_deg, 1.0);
  EXPECT_GT(faster.max_gain_difference_dB, 1.0);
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
