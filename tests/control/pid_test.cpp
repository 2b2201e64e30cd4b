#include "hydrosteer/control/pid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "closed_loop_support.hpp"

namespace hydrosteer::control {
namespace {

constexpr double kT = 1.0e-3;

Measurement at(double position_m) {
  Measurement m;
  m.position_m = position_m;
  m.pressure1_Pa = m.pressure2_Pa = 7.5e6;
  return m;
}

ReferenceSample to(double position_m) { return {position_m, 0.0, 0.0, 0.0}; }

TEST(Pid, ParallelFormWithDerivativeOnMeasurement) {
  PidGains g;
  g.proportional_V_per_m = 100.0;
  g.integral_V_per_m_s = 1000.0;
  g.derivative_V_s_per_m = 2.0;
  g.derivative_filter_time_constant_s = 0.0;
  Pid pid(g, kT);
  // First sample: P only (I starts at 0, no derivative before a second sample).
  EXPECT_DOUBLE_EQ(pid.update(at(0.0), to(0.01)).voltage_V, 1.0);
  // Second: I = K_i T e = 0.01 V; D = -K_d (y_k - y_k-1)/T = -2 * 1e-4 / 1e-3 = -0.2 V.
  const Command c = pid.update(at(1.0e-4), to(0.01));
  EXPECT_NEAR(c.voltage_V, 100.0 * (0.01 - 1e-4) + 0.01 - 0.2, 1e-12);
  // A reference step causes no derivative kick (derivative acts on y only).
  Pid kick(g, kT);
  (void)kick.update(at(0.0), to(0.0));
  EXPECT_NEAR(kick.update(at(0.0), to(0.01)).voltage_V, 1.0, 1e-12);
}

TEST(Pid, FeedforwardAddsVelocityAndAccelerationTermsAndIsOffByDefault) {
  PidGains g;
  g.proportional_V_per_m = 100.0;
  g.integral_V_per_m_s = 0.0;
  const ReferenceSample moving{0.01, 0.05, 0.4, 0.0};
  Pid plain(g, kT);
  EXPECT_DOUBLE_EQ(plain.update(at(0.0), moving).voltage_V, 1.0);  // defaults: no feedforward
  g.velocity_feedforward_V_s_per_m = 36.0;
  g.acceleration_feedforward_V_s2_per_m = 0.5;
  Pid pid(g, kT);
  EXPECT_NEAR(pid.update(at(0.0), moving).voltage_V, 1.0 + 36.0 * 0.05 + 0.5 * 0.4, 1e-12);
  // A gain change stays bumpless with the feedforward in the output.
  (void)pid.update(at(1.0e-4), moving);
  const double before = pid.update(at(2.0e-4), moving).voltage_V;
  PidGains other = g;
  other.velocity_feedforward_V_s_per_m = 10.0;
  other.proportional_V_per_m = 300.0;
  ASSERT_TRUE(pid.set_gains(other));
  EXPECT_NEAR(pid.update(at(2.0e-4), moving).voltage_V, before, 1e-9);
}

TEST(Pid, DerivativeFilterIsFirstOrderWithItsTimeConstant) {
  // A position ramp of 0.1 m/s: the filtered velocity approaches 0.1 m/s as 1 - exp(-t/T_f)
  // (backward Euler: (T_f/(T_f+T))^k).
  PidGains g;
  g.proportional_V_per_m = 0.0;
  g.integral_V_per_m_s = 0.0;
  g.derivative_V_s_per_m = 1.0;
  g.derivative_filter_time_constant_s = 0.01;
  Pid pid(g, kT);
  (void)pid.update(at(0.0), to(0.0));
  const int n = 10;
  for (int k = 1; k <= n; ++k) (void)pid.update(at(1.0e-4 * k), to(0.0));
  const double expected = 0.1 * (1.0 - std::pow(0.01 / 0.011, n));
  EXPECT_NEAR(pid.signals()[4], expected, 1e-12);
}

TEST(Pid, GainChangeIsBumpless) {
  Pid pid(PidGains{}, kT);
  double y = 0.0;
  Command last;
  for (int k = 0; k < 200; ++k) {
    last = pid.update(at(y), to(0.002 * std::sin(k * 0.01)));
    y += 1.0e-6;
  }
  PidGains other;
  other.proportional_V_per_m = 3000.0;
  other.integral_V_per_m_s = 1.0e3;
  other.derivative_V_s_per_m = 5.0;
  ASSERT_TRUE(pid.set_gains(other));
  // The next sample with the same inputs moves only by the new integral increment and the
  // derivative filter's step: no proportional jump of (3000 - 1500) * e.
  const double e = pid.signals()[0];
  const Command next = pid.update(at(y), to(0.002 * std::sin(200 * 0.01)));
  EXPECT_LT(std::abs(next.voltage_V - last.voltage_V), 0.05);
  EXPECT_GT(std::abs((3000.0 - 1500.0) * e), 0.5);  // what a naive switch would have jumped
  PidGains invalid;
  invalid.proportional_V_per_m = -1.0;
  EXPECT_FALSE(pid.set_gains(invalid));
  EXPECT_EQ(pid.gains().proportional_V_per_m, 3000.0);
}

TEST(Pid, PresetOutputGivesABumplessStart) {
  Pid pid(PidGains{}, kT);
  pid.preset_output(2.5);
  EXPECT_NEAR(pid.update(at(0.0), to(0.0)).voltage_V, 2.5, 1e-12);
}

/// A 50 mm step (the proportional term alone asks for 75 V): the valve saturates for about
/// 0.2 s while the piston runs at full speed. Without anti-windup the integrator accumulates
/// K_i * integral(e) ~ 5e4 * 0.05 * 0.1 = 250 V of stored command that must be unwound by an
/// overshoot; back-calculation and conditional integration keep the integrator near the limit.
double step_overshoot_m(AntiWindup strategy) {
  testing::RunOptions o;
  o.reference = sim::SmoothStepReference{0.05, 0.1, 2.0e-3, 0.0};
  o.duration_s = 1.5;
  o.settle_s = 0.0;
  o.record = true;
  PidGains g;
  g.anti_windup = strategy;
  const auto stats = testing::run_tracking(g, o);
  const double most_negative_error = *std::min_element(stats.errors_m.begin(), stats.errors_m.end());
  return -most_negative_error;  // y - r at its largest
}

TEST(Pid, AntiWindupCutsTheOvershootOfASaturatedStep) {
  const double none = step_overshoot_m(AntiWindup::kNone);
  const double back = step_overshoot_m(AntiWindup::kBackCalculation);
  const double conditional = step_overshoot_m(AntiWindup::kConditional);
  RecordProperty("overshoot_none_mm", std::to_string(none * 1e3));
  RecordProperty("overshoot_back_calculation_mm", std::to_string(back * 1e3));
  RecordProperty("overshoot_conditional_mm", std::to_string(conditional * 1e3));
  EXPECT_GT(none, 5.0e-3);  // centimetre-class overshoot without anti-windup
  EXPECT_LT(back, 0.2 * none);
  EXPECT_LT(conditional, 0.2 * none);
}

}  // namespace
}  // namespace hydrosteer::control
