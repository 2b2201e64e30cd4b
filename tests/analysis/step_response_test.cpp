// Step-response metrics against the analytic first- and second-order responses, whose rise
// time, overshoot, peak time and settling time are computed here independently (closed forms,
// or root-finding on the analytic expression), not by the function under test.
#include "hydrosteer/analysis/step_response.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

namespace hydrosteer::analysis {
namespace {

struct Record {
  std::vector<double> t, y;
};

/// y(t - start) sampled every `dt` over [0, duration], y = initial before the start.
Record sample(const std::function<double(double)>& response, double start, double duration,
              double dt, double initial = 0.0) {
  Record r;
  const auto count = static_cast<std::size_t>(std::llround(duration / dt));
  for (std::size_t i = 0; i <= count; ++i) {
    const double t = static_cast<double>(i) * dt;
    r.t.push_back(t);
    r.y.push_back(t < start ? initial : response(t - start));
  }
  return r;
}

/// Bisection for f(t) = 0 on [a, b] with f(a), f(b) of opposite signs.
double root(const std::function<double(double)>& f, double a, double b) {
  double fa = f(a);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (a + b);
    const double fm = f(mid);
    if ((fm > 0.0) == (fa > 0.0)) {
      a = mid;
      fa = fm;
    } else {
      b = mid;
    }
  }
  return 0.5 * (a + b);
}

TEST(StepMetrics, FirstOrderLagHasTheClosedFormRiseAndSettlingTimes) {
  constexpr double kTau = 0.05;
  const auto y = [](double t) { return 1.0 - std::exp(-t / kTau); };
  const Record r = sample(y, 0.0, 2.0, 1e-3);
  StepSpec spec;
  spec.final_m = 1.0;
  const StepMetrics m = step_metrics(r.t, r.y, spec);
  EXPECT_NEAR(m.rise_time_s, kTau * std::log(9.0), 1e-5);        // 109.86 ms
  EXPECT_NEAR(m.settling_time_s, kTau * std::log(50.0), 1e-5);   // 195.60 ms
  EXPECT_NEAR(m.overshoot_percent, 0.0, 1e-12);
  EXPECT_NEAR(m.final_value_m, 1.0, 1e-12);
  EXPECT_NEAR(m.steady_state_error_m, 0.0, 1e-12);
  EXPECT_NEAR(m.initial_value_m, 0.0, 1e-15);
  EXPECT_TRUE(m.settled);
}

class StepMetricsSecondOrder : public ::testing::TestWithParam<double> {};

TEST_P(StepMetricsSecondOrder, UnderdampedStepHasTheAnalyticOvershootPeakRiseAndSettling) {
  const double zeta = GetParam();
  constexpr double kWn = 50.0, kStart = 0.2, kHeight = -0.03, kInitial = 0.01;
  const double wd = kWn * std::sqrt(1.0 - zeta * zeta);
  const auto unit = [&](double t) {
    return 1.0 - std::exp(-zeta * kWn * t) *
                     (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t));
  };
  // A step down from 10 mm by 30 mm at 0.2 s: direction and offset are part of the test.
  StepSpec spec;
  spec.start_s = kStart;
  spec.initial_m = kInitial;
  spec.final_m = kInitial + kHeight;
  const auto metrics = [&](double dt) {
    const Record r = sample([&](double t) { return kInitial + kHeight * unit(t); }, kStart, 4.0,
                            dt, kInitial);
    return step_metrics(r.t, r.y, spec);
  };
  const StepMetrics m = metrics(1e-3);
  const StepMetrics fine = metrics(1e-4);

  const double peak_time = std::numbers::pi / wd;
  const double t10 = root([&](double t) { return unit(t) - 0.1; }, 0.0, peak_time);
  const double t90 = root([&](double t) { return unit(t) - 0.9; }, 0.0, peak_time);
  // Settling: scan the exact response back from the end for the last exit of the 2 % band.
  double last_out = 0.0;
  for (double t = 3.5; t > 0.0; t -= 1e-5) {
    if (std::abs(unit(t) - 1.0) > 0.02) {
      last_out = root([&](double s) { return std::abs(unit(s) - 1.0) - 0.02; }, t, t + 1e-5);
      break;
    }
  }
  ASSERT_GT(last_out, 0.0);
  // The peak is the largest sample (as stepinfo): within (dt/2)^2 |y''|/2 of the true peak.
  const double overshoot = 100.0 * std::exp(-std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta));
  EXPECT_NEAR(m.overshoot_percent, overshoot, 1e-2);
  EXPECT_NEAR(fine.overshoot_percent, overshoot, 1e-4);
  EXPECT_NEAR(m.peak_time_s, peak_time, 0.5e-3);  // the sample nearest the peak
  // The crossings are interpolated linearly between samples: at 1 ms their error is a few us
  // (dt^2/8 |y''| / |y'|), and it falls with dt^2 (0.1 ms: 100 times smaller).
  EXPECT_NEAR(m.rise_time_s, t90 - t10, 2e-5);
  EXPECT_NEAR(m.settling_time_s, last_out, 2e-5);
  EXPECT_NEAR(fine.rise_time_s, t90 - t10, 2e-7);
  EXPECT_NEAR(fine.settling_time_s, last_out, 2e-7);

  EXPECT_NEAR(m.steady_state_error_m, 0.0, 1e-9);
  EXPECT_NEAR(m.initial_value_m, kInitial, 1e-15);
  EXPECT_TRUE(m.settled);
  std::cout << "zeta " << zeta << ": rise " << m.rise_time_s << " s (exact " << t90 - t10
            << "), overshoot " << m.overshoot_percent << " %, settling " << m.settling_time_s
            << " s (exact " << last_out << ")\n";
}

INSTANTIATE_TEST_SUITE_P(Damping, StepMetricsSecondOrder, ::testing::Values(0.2, 0.5, 0.7));

TEST(StepMetrics, SteadyStateErrorIsTheReferenceMinusTheFinalValue) {
  // A loop that settles 5 % short of a 20 mm step (a proportional loop against a load).
  constexpr double kTau = 0.02;
  const auto y = [](double t) { return 0.019 * (1.0 - std::exp(-t / kTau)); };
  const Record r = sample(y, 0.0, 1.0, 1e-3);
  StepSpec spec;
  spec.final_m = 0.02;
  const StepMetrics m = step_metrics(r.t, r.y, spec);
  EXPECT_NEAR(m.steady_state_error_m, 0.001, 1e-9);
  // Rise and settling are the response's own (relative to its final value), as stepinfo.
  EXPECT_NEAR(m.rise_time_s, kTau * std::log(9.0), 1e-5);
  EXPECT_NEAR(m.settling_time_s, kTau * std::log(50.0), 1e-5);
}

TEST(StepMetrics, ARecordThatEndsBeforeTheResponseSettlesSaysSo) {
  // Lightly damped: still ringing outside the band in the final window.
  const auto y = [](double t) { return 1.0 - std::exp(-0.5 * t) * std::cos(30.0 * t); };
  const Record r = sample(y, 0.0, 2.0, 1e-3);
  StepSpec spec;
  spec.final_m = 1.0;
  const StepMetrics m = step_metrics(r.t, r.y, spec);
  EXPECT_FALSE(m.settled);
}

TEST(StepMetrics, NoStepInTheResponseGivesNaNNotNumbers) {
  const Record r = sample([](double) { return 0.0; }, 0.0, 1.0, 1e-3);
  StepSpec spec;
  spec.final_m = 0.01;
  const StepMetrics m = step_metrics(r.t, r.y, spec);
  EXPECT_TRUE(std::isnan(m.rise_time_s));
  EXPECT_TRUE(std::isnan(m.overshoot_percent));
  EXPECT_TRUE(std::isnan(m.settling_time_s));
  EXPECT_NEAR(m.steady_state_error_m, 0.01, 1e-15);
  EXPECT_THROW((void)step_metrics(std::vector<double>{0.0, 1.0}, std::vector<double>{0.0}, spec),
               std::invalid_argument);
}

}  // namespace
}  // namespace hydrosteer::analysis
