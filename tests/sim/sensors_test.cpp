#include "hydrosteer/sim/sensors.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

namespace hydrosteer::sim {
namespace {

TEST(Quantise, BipolarConverterHasAnExactZeroCodeAndSpanOverTwoToTheNLsb) {
  // 12-bit +-10 V D/A: LSB = 20 V / 4096 = 4.8828125 mV; 0 V is code 2048.
  const double lsb = 20.0 / 4096.0;
  EXPECT_EQ(quantise(0.0, -10.0, 10.0, 12), 0.0);
  EXPECT_EQ(quantise(0.4 * lsb, -10.0, 10.0, 12), 0.0);
  EXPECT_DOUBLE_EQ(quantise(0.6 * lsb, -10.0, 10.0, 12), lsb);
  EXPECT_DOUBLE_EQ(quantise(-10.0, -10.0, 10.0, 12), -10.0);
  // The top code is one LSB below the upper end of the range.
  EXPECT_DOUBLE_EQ(quantise(10.0, -10.0, 10.0, 12), 10.0 - lsb);
  EXPECT_DOUBLE_EQ(quantise(25.0, -10.0, 10.0, 12), 10.0 - lsb);
  EXPECT_EQ(quantise(3.3, -10.0, 10.0, 0), 3.3);  // 0 bits: no quantisation
}

TEST(Quantise, PositionChannelResolutionIsBelowTheSensorAccuracy) {
  // 16-bit over the 500 mm span: 7.63 um, well inside the MTS sensor's 0.1 mm accuracy.
  const SensorParameters p;
  const double lsb = (p.position.max_value - p.position.min_value) / 65536.0;
  EXPECT_NEAR(lsb, 7.63e-6, 0.01e-6);
  EXPECT_NEAR(quantise(0.0123456, p.position.min_value, p.position.max_value, 16), 0.0123456,
              0.5 * lsb + 1e-15);
}

TEST(Actuate, NullCommandLeavesTheValveAtNull) {
  EXPECT_EQ(actuate(0.0, ActuatorParameters{}), 0.0);
  EXPECT_EQ(actuate(std::nan(""), ActuatorParameters{}), 0.0);
}

model::PlantState state_at(double position_m, double p1_Pa, double p2_Pa) {
  model::PlantState x;
  x.position() = position_m;
  x.pressure1() = p1_Pa;
  x.pressure2() = p2_Pa;
  return x;
}

TEST(Sensors, IdealPassesTruthAndSameSeedReplaysTheNoise) {
  SensorParameters ideal;
  ideal.ideal = true;
  Sensors exact(ideal, 1e-3);
  const auto x = state_at(0.01234567, 7.1e6, 6.9e6);
  const auto m = exact.sample(0.0, x, 1.5);
  EXPECT_EQ(m.position_m, x.position());
  EXPECT_EQ(m.pressure1_Pa, x.pressure1());
  EXPECT_EQ(m.true_acceleration_m_per_s2, 1.5);

  SensorParameters noisy;  // rig defaults: noise on, 16-bit A/D
  Sensors a(noisy, 1e-3);
  Sensors b(noisy, 1e-3);
  double sum_sq = 0.0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const auto ma = a.sample(i * 1e-3, x, 0.0);
    const auto mb = b.sample(i * 1e-3, x, 0.0);
    ASSERT_EQ(ma.position_m, mb.position_m);
    sum_sq += (ma.position_m - x.position()) * (ma.position_m - x.position());
  }
  // Noise 30 um (1 sigma) plus quantisation (LSB / sqrt(12) = 2.2 um): RMS within 10 %.
  const double expected = std::sqrt(3.0e-5 * 3.0e-5 + 7.63e-6 * 7.63e-6 / 12.0);
  EXPECT_NEAR(std::sqrt(sum_sq / n) / expected, 1.0, 0.1);
  a.reset();
  Sensors c(noisy, 1e-3);
  EXPECT_EQ(a.sample(0.0, x, 0.0).position_m, c.sample(0.0, x, 0.0).position_m);
}

TEST(Sensors, DelayShiftsByWholeSamplesAndLowPassHasItsTimeConstant) {
  SensorParameters p;
  p.position = {-0.25, 0.25, 0, 0.0, 3, 0.0};  // no A/D, no noise, 3-sample delay
  Sensors delayed(p, 1e-3);
  for (int i = 0; i < 10; ++i) {
    const double truth = 0.001 * i;
    const double seen = delayed.sample(i * 1e-3, state_at(truth, 0, 0), 0.0).position_m;
    EXPECT_DOUBLE_EQ(seen, 0.001 * std::max(0, i - 3)) << "sample " << i;
  }

  const double cutoff_Hz = 10.0;
  p.position = {-0.25, 0.25, 0, 0.0, 0, cutoff_Hz};
  Sensors filtered(p, 1e-3);
  (void)filtered.sample(0.0, state_at(0.0, 0, 0), 0.0);  // primes the filter at 0
  // Step to 10 mm: after one time constant tau = 1/(2 pi fc) the output is 1 - 1/e of it.
  const int tau_samples = static_cast<int>(std::lround(1.0 / (2.0 * M_PI * cutoff_Hz) / 1e-3));
  double y = 0.0;
  for (int i = 1; i <= tau_samples; ++i) y = filtered.sample(i * 1e-3, state_at(0.01, 0, 0), 0.0).position_m;
  EXPECT_NEAR(y / 0.01, 1.0 - std::exp(-tau_samples * 1e-3 * 2.0 * M_PI * cutoff_Hz), 1e-12);
  EXPECT_NEAR(y / 0.01, 1.0 - std::exp(-1.0), 0.02);
}

TEST(Sensors, OffsetBiasesTheReadingBeforeTheDelayAndTheAdClamp) {
  SensorParameters p;
  p.position = {-0.25, 0.25, 0, 0.0, 2, 0.0, 1.5e-3};  // no A/D, no noise, 2-sample delay
  p.pressure1 = {0.0, 20.0e6, 0, 0.0, 0, 0.0, -1.0e5};
  p.pressure2 = {0.0, 20.0e6, 16, 0.0, 0, 0.0, 2.0e5};  // 16-bit A/D: the bias reaches the clamp
  Sensors biased(p, 1e-3);
  for (int i = 0; i < 5; ++i) {
    const auto m = biased.sample(i * 1e-3, state_at(0.001 * i, 7.0e6, 19.9e6), 0.0);
    // The delay line holds biased values: before it fills, the first (biased) sample.
    EXPECT_DOUBLE_EQ(m.position_m, 0.001 * std::max(0, i - 2) + 1.5e-3) << "sample " << i;
    EXPECT_DOUBLE_EQ(m.pressure1_Pa, 6.9e6);
    // 19.9 MPa + 0.2 MPa is beyond the 20 MPa range: the top code, not 20.1 MPa.
    EXPECT_DOUBLE_EQ(m.pressure2_Pa, 20.0e6 - 20.0e6 / 65536.0);
  }
  SensorParameters ideal = p;
  ideal.ideal = true;  // ideal sensors pass the truth: no bias either
  Sensors exact(ideal, 1e-3);
  EXPECT_EQ(exact.sample(0.0, state_at(0.004, 7.0e6, 19.9e6), 0.0).pressure1_Pa, 7.0e6);
  p.position.offset = std::nan("");
  EXPECT_THROW(Sensors(p, 1e-3), std::invalid_argument);
}

/// The converter law as first written (std::ldexp and std::round): quantise computes it
/// without libm calls and must agree bit for bit, ties and signed zeros included.
double quantise_by_libm(double value, double lo, double hi, int bits) {
  if (value < lo) value = lo;
  if (value > hi) value = hi;
  if (bits <= 0) return value;
  const double codes = std::ldexp(1.0, bits);
  const double lsb = (hi - lo) / codes;
  double code = std::round((value - lo) / lsb);
  if (code > codes - 1.0) code = codes - 1.0;
  return lo + code * lsb;
}

TEST(Quantise, AgreesBitForBitWithTheLibmFormulaIncludingTiesAndZeros) {
  const auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  std::mt19937_64 generator(5);
  std::uniform_real_distribution<double> unit(-1.2, 1.2);
  const std::array<std::array<double, 2>, 4> ranges{{{-10.0, 10.0}, {-0.25, 0.25}, {0.0, 20.0e6},
                                                     {-0.0, 1.0}}};
  for (const auto& [lo, hi] : ranges) {
    for (int bits = 0; bits <= 40; ++bits) {
      const double lsb = (hi - lo) / std::ldexp(1.0, bits);
      for (int i = 0; i < 200; ++i) {
        const double x = lo + (hi - lo) * (0.5 + unit(generator));
        // x, and a value exactly half an LSB above a code (a tie), when representable.
        const double code = std::floor((x - lo) / lsb);
        for (const double v : {x, lo + (code + 0.5) * lsb, lo, hi, 0.0, -0.0}) {
          ASSERT_TRUE(same(quantise(v, lo, hi, bits), quantise_by_libm(v, lo, hi, bits)))
              << v << " in [" << lo << ", " << hi << "] at " << bits << " bits";
        }
      }
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(quantise(nan, -1.0, 1.0, 12)));
}

}  // namespace
}  // namespace hydrosteer::sim
