// Each controller closes the loop on the simulated rig (built-in plant, rig sensors with noise
// and quantisation, 12-bit D/A, 1 kHz) and tracks the nominal feasible reference, a 20 mm,
// 1 Hz sine. Errors are taken after 1 s: the sine starts at full velocity (126 mm/s) while the
// piston is at rest, a start-up transient that no causal controller avoids.
//
// Bounds. PID: a PI loop around the integrating valve-cylinder plant (velocity gain
// K_q = K_v sqrt(p_s) / A = 27.1 mm/(s V)) is type 2, so its steady sine error is set by the
// reference acceleration: |e| ~ |r''| / (K_i K_q) = 0.79 / (5e4 * 0.0271) = 0.58 mm; the bound
// 1.0 mm leaves room for the hydraulic ringing and sensor noise. Model-based laws: the paper
// reports peak errors of 3.6 mm (ABC) and 2.3 mm (ABSMC-DO) without disturbance on its rig;
// on a reference five times smaller and a plant that matches the design model, the simulated
// loop must do at least that well, and ABSMC-DO (which cancels the model error with its ESO)
// must beat ABC.

#include <gtest/gtest.h>

#include "closed_loop_support.hpp"

namespace hydrosteer::control {
namespace {

using testing::RunOptions;
using testing::run_tracking;

TEST(ClosedLoop, PidTracksTheNominalSine) {
  const auto stats = run_tracking(PidGains{});
  EXPECT_LT(stats.max_abs_error_m, 1.0e-3);
  EXPECT_EQ(stats.saturated_ticks, 0);
  EXPECT_EQ(stats.faults, 0);
}

TEST(ClosedLoop, AbcTracksTheNominalSine) {
  const auto stats = run_tracking(AbcGains{});
  EXPECT_LT(stats.max_abs_error_m, 3.6e-3);
  EXPECT_LT(stats.rms_error_m, 1.02e-3);  // the paper's ABC RMSE, Table 2
  EXPECT_EQ(stats.saturated_ticks, 0);
}

TEST(ClosedLoop, AbsmcDoTracksTheNominalSineBetterThanAbc) {
  const auto absmc = run_tracking(AbsmcDoGains{});
  const auto abc = run_tracking(AbcGains{});
  EXPECT_LT(absmc.max_abs_error_m, 2.3e-3);
  EXPECT_LT(absmc.rms_error_m, 0.84e-3);  // the paper's ABSMC-DO RMSE, Table 2
  EXPECT_LT(absmc.rms_error_m, abc.rms_error_m);
  EXPECT_EQ(absmc.saturated_ticks, 0);
}

TEST(ClosedLoop, AbsmcDoRejectsAThousandNewtonLoadStep) {
  // Paper 4.2.3: external force of 1000 N; its ABSMC-DO peak error was 4.7 mm.
  RunOptions o;
  o.disturbance.profile = sim::ConstantForce{1000.0};
  o.disturbance.on_s = 2.0;
  const auto stats = run_tracking(AbsmcDoGains{}, o);
  EXPECT_LT(stats.max_abs_error_m, 4.7e-3);
  EXPECT_EQ(stats.saturated_ticks, 0);
}

TEST(ClosedLoop, PaperGainsWorkWithIdealStateSoTheLimitIsStateAcquisition) {
  // With the true velocity and acceleration the corrected law with the paper's gains and the
  // semi-implicit ESO tracks to a fraction of a millimetre at 1 kHz: the paper's gains are not
  // unstable at this rate. What limits the rig is how x2 and x3 are obtained.
  AbsmcDoGains ideal;
  ideal.state_acquisition = StateAcquisition::kIdeal;
  const auto stats = run_tracking(ideal);
  EXPECT_LT(stats.max_abs_error_m, 0.5e-3);
}

TEST(ClosedLoop, AHighLipschitzDifferentiatorMakesTheLoopChatter) {
  // The aided differentiator must cover |a - a_fb| = F/m = 10 m/s^2 for a 1000 N load; its
  // sampled sgn() then kicks the velocity estimate by lambda0 L T = 11 mm/s each period, times
  // |theta2|/g0 = 37 V s/m: 0.4 V of chattering, and the error grows in proportion to L.
  // With L = 40 m/s^2 (cover for a 4000 N load) the peak error is several times that of the
  // kinematic observer (default) on the same run; at L = 80 the valve starts to saturate.
  AbsmcDoGains chattering;
  chattering.state_acquisition = StateAcquisition::kAidedDifferentiator;
  chattering.differentiator_lipschitz_m_per_s2 = 40.0;
  const auto bad = run_tracking(chattering);
  const auto good = run_tracking(AbsmcDoGains{});
  EXPECT_GT(bad.max_abs_error_m, 5.0 * good.max_abs_error_m);
  EXPECT_GT(bad.rms_error_m, 5.0 * good.rms_error_m);
  chattering.differentiator_lipschitz_m_per_s2 = 80.0;
  EXPECT_GT(run_tracking(chattering).saturated_ticks, 10);
  EXPECT_EQ(good.saturated_ticks, 0);
}

TEST(ClosedLoop, PaperPidGainsReadAsSiUnitsDoNotMoveThePiston) {
  // kp = 0.0005 V/m would command 10 uV for a 20 mm error: the piston stays where it is and
  // the error equals the reference. (The integral term alone, 0.04 V/(m s), is as weak.)
  PidGains paper;
  paper.proportional_V_per_m = 0.0005;
  paper.integral_V_per_m_s = 0.04;
  paper.derivative_V_s_per_m = 1.5;
  const auto stats = run_tracking(paper);
  EXPECT_GT(stats.max_abs_error_m, 0.9 * 0.02);
}

}  // namespace
}  // namespace hydrosteer::control
