#include "hydrosteer/analysis/decay_ratio_tuning.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace hydrosteer::analysis {
namespace {

TEST(DecayRatio, MeasuresASyntheticDampedOscillation) {
  // y = 1 - e^{-zeta w t} cos(w_d t): successive overshoots decay by exp(2 pi zeta/sqrt(1-z^2)).
  const double zeta = 0.2155, w = 2.0 * std::numbers::pi * 10.0, wd = w * std::sqrt(1.0 - zeta * zeta);
  std::vector<double> y;
  for (int k = 0; k < 5000; ++k) {
    const double t = k * 1e-4;
    y.push_back(1.0 - std::exp(-zeta * w * t) * std::cos(wd * t));
  }
  const StepOscillation o = measure_oscillation(y, 1.0, 1e-4, 1e-3);
  ASSERT_TRUE(o.has_two_peaks);
  EXPECT_NEAR(o.decay_ratio, std::exp(2.0 * std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta)), 0.05);
  EXPECT_NEAR(o.period_s, 2.0 * std::numbers::pi / wd, 2e-4);
}

TEST(DecayRatio, AttenuationCurveTable) {
  const control::PidGains pid = attenuation_curve_pid(1000.0, 0.05);
  EXPECT_DOUBLE_EQ(pid.proportional_V_per_m, 1250.0);             // delta = 0.8 delta_s
  EXPECT_DOUBLE_EQ(pid.integral_V_per_m_s, 1250.0 / (0.3 * 0.05));  // T_i = 0.3 T_s
  EXPECT_DOUBLE_EQ(pid.derivative_V_s_per_m, 1250.0 * 0.1 * 0.05);   // T_d = 0.1 T_s
}

TEST(DecayRatio, TuningFindsAFourToOneGainOnTheRigWithValveDynamics) {
  model::PlantParameters rig;
  rig.valve.dynamics = model::ValveDynamics::kSecondOrder;  // Table 1: omega_sv = 150 rad/s
  const DecayRatioTuningResult r = tune_pid_by_decay_ratio(rig, sim::SimulationSettings{});
  ASSERT_TRUE(r.converged);
  // Re-simulate the found P loop independently: its step response really decays 4:1.
  const StepOscillation check =
      proportional_step_oscillation(rig, sim::SimulationSettings{}, {}, r.decay_gain_V_per_m);
  ASSERT_TRUE(check.has_two_peaks);
  EXPECT_NEAR(check.decay_ratio, 4.0, 0.1);
  EXPECT_NEAR(check.period_s, r.period_s, 1e-3);
  // The oscillation is the loop's, not the hydraulic ringing (8 ms): it is set by the spool
  // lag (150 rad/s) around the integrating cylinder, tens of milliseconds.
  EXPECT_GT(r.period_s, 0.02);
  RecordProperty("decay_gain_V_per_m", std::to_string(r.decay_gain_V_per_m));
  RecordProperty("period_s", std::to_string(r.period_s));
}

TEST(DecayRatio, StaticValveHasNoFourToOneGain) {
  // Paper eq. (3) without spool dynamics: an integrator and the lightly damped hydraulic mode.
  // The dominant pole stays real until the hydraulic mode destabilises: no 4:1 decay exists.
  const DecayRatioTuningResult r =
      tune_pid_by_decay_ratio(model::PlantParameters{}, sim::SimulationSettings{});
  EXPECT_FALSE(r.converged);
}

}  // namespace
}  // namespace hydrosteer::analysis
