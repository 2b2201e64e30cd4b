#include "hydrosteer/analysis/sampled_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/control/absmc_do.hpp"
#include "hydrosteer/control/arc_leso.hpp"
#include "hydrosteer/control/measurement_predictor.hpp"
#include "hydrosteer/control/proportional.hpp"

namespace hydrosteer::analysis {
namespace {

/// The loop's flat state just before tick `k` of a noise-free run of `experiment` (with its
/// map, which differences it).
template <class C>
typename SampledLoopMap<C>::State state_before(const sim::Assembly& experiment,
                                               SampledLoopMap<C>& map, const C& prototype,
                                               std::int64_t k) {
  sim::Simulator simulator = experiment.simulator();
  C controller = prototype;
  sim::NullObserver none;
  sim::Stepper stepper = simulator.begin_run(controller);
  while (stepper.tick() < k) {
    EXPECT_TRUE(stepper.close_loop(controller, none));
    EXPECT_EQ(stepper.advance(), sim::RunStatus::kCompleted);
  }
  return map.pack(stepper.state(), simulator, controller);
}

double rmse_noise_free(const sim::Scenario& scenario, const control::ControllerConfig& config) {
  const Experiment x = make_experiment(noise_free(scenario));
  const RunOutcome outcome = run(x, config);
  EXPECT_TRUE(outcome.result.ok());
  return outcome.metrics.after_transient.rmse_m;
}

// A known linear case: u = k_p (r - y) has du/dy = -k_p exactly, and nothing else in the
// plant state enters the command. With one period of sensor delay the command reads the
// delay line instead, so the derivative moves to the line's entry: the delay line is state.
TEST(SampledLoop, TheCommandRowOfAProportionalLoopIsMinusItsGainOnWhatTheLawReads) {
  constexpr double kGain_V_per_m = 400.0;
  for (int delay : {0, 1}) {
    sim::Scenario s = paper_scenario(PaperExperiment::kNoDisturbance);
    s.sensors.position.delay_samples = delay;
    s.sensors.pressure1.delay_samples = delay;
    s.sensors.pressure2.delay_samples = delay;
    const sim::Assembly x(noise_free(s));
    control::ProportionalGains gains;
    gains.proportional_V_per_m = kGain_V_per_m;
    const control::Proportional law(gains, s.simulation.control_period_s);
    SampledLoopMap<control::Proportional> map(x, law);
    ASSERT_EQ(map.sensor_states(), static_cast<std::size_t>(3 * delay));
    const auto z = state_before(x, map, law, 1500);
    std::vector<double> steps(z.size());
    for (std::size_t i = 0; i < z.size(); ++i) steps[i] = 1e-6 * std::max(std::abs(z[i]), 1e-3);
    const LoopJacobian loop = map.jacobian(1500, z, steps, 1e-5);
    const Eigen::Index position = 0, delayed_position = 6;
    const Eigen::Index reads = delay == 0 ? position : delayed_position;
    EXPECT_NEAR(loop.c[reads], -kGain_V_per_m, 1e-6 * kGain_V_per_m) << "delay " << delay;
    for (Eigen::Index i = 0; i < loop.c.size(); ++i) {
      if (i != reads) {
        EXPECT_NEAR(loop.c[i], 0.0, 1e-6 * kGain_V_per_m) << i << " delay " << delay;
      }
    }
    if (delay == 1) {
      // The line shifts: the position read next tick is the position now.
      EXPECT_NEAR(loop.j(delayed_position, position), 1.0, 1e-9);
      EXPECT_NEAR(loop.j(delayed_position, delayed_position), 0.0, 1e-9);
    }
  }
}

// The product of the frozen Jacobians along the run predicts what happens to a small
// perturbation of the real (nonlinear) loop over 20 periods: the finite differences are right,
// sensor memory and controller state included.
void expect_jacobians_predict_the_simulated_growth(const sim::Scenario& s) {
  const sim::Assembly x(noise_free(s));
  const control::AbsmcDo law(control::AbsmcDoGains{}, x.design_plant(), 1e-3);
  SampledLoopMap<control::AbsmcDo> map(x, law);
  constexpr std::int64_t kStart = 2000;
  auto z = state_before(x, map, law, kStart);
  const std::size_t n = z.size();
  std::vector<double> steps(n), perturbed = z;
  Eigen::VectorXd delta0(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const double scale = std::max(std::abs(z[i]), 1e-6);
    steps[i] = 1e-6 * scale;
    delta0[static_cast<Eigen::Index>(i)] = 1e-6 * scale * (i % 2 == 0 ? 1.0 : -1.0);
    perturbed[i] += delta0[static_cast<Eigen::Index>(i)];
  }
  const auto en = static_cast<Eigen::Index>(n);
  Eigen::MatrixXd product = Eigen::MatrixXd::Identity(en, en);
  for (std::int64_t k = kStart; k < kStart + 20; ++k) {
    product = map.jacobian(k, z, steps, 1e-5).j * product;
    z = map.advance(k, z).next;
    perturbed = map.advance(k, perturbed).next;
  }
  Eigen::VectorXd simulated(en);
  for (std::size_t i = 0; i < n; ++i) simulated[static_cast<Eigen::Index>(i)] = perturbed[i] - z[i];
  const Eigen::VectorXd predicted = product * delta0;
  // Relative to each coordinate's scale (pressures in Pa, positions in m).
  for (Eigen::Index i = 0; i < en; ++i) {
    const double scale = std::max(std::abs(predicted[i]), 1e-3 * predicted.cwiseAbs().maxCoeff());
    EXPECT_NEAR(simulated[i], predicted[i], 1e-3 * scale) << "coordinate " << i;
  }
  EXPECT_GT(predicted.norm(), 0.0);
}

TEST(SampledLoop, JacobiansPredictTheSimulatedGrowthOfASmallPerturbation) {
  sim::Scenario s = paper_scenario(PaperExperiment::kNoDisturbance);
  s.sensors.position.delay_samples = 1;  // the delay line takes part
  expect_jacobians_predict_the_simulated_growth(s);
}

// The same with delays inside the period: the position's tap and the actuator's delayed
// commands are loop state too (sim::Simulator::read_sensor_memory).
TEST(SampledLoop, JacobiansPredictTheGrowthWithFractionalSensorAndActuatorDelays) {
  sim::Scenario s = paper_scenario(PaperExperiment::kNoDisturbance);
  s.sensors.position.delay_s = 1.5e-3;  // one line entry and one tap
  s.actuator.delay_s = 0.4e-3;          // one command still to reach the valve
  const sim::Assembly x(noise_free(s));
  ASSERT_EQ(x.simulator().sensor_memory_size(), 3U);
  expect_jacobians_predict_the_simulated_growth(s);
}

// The stable case: the paper's ABSMC-DO gains on the paper's rig at 1 kHz (static valve). The
// analysis finds rho < 1 everywhere and a gain margin of about 1.2 dB; simulations confirm
// both: the loop tracks, a valve 10 % stronger than the design model (0.8 dB, inside the
// margin) still tracks, and one 30 % stronger (2.3 dB, beyond it) oscillates at the valve's
// limit.
TEST(SampledLoop, PaperGainsAt1kHzAreStableWithTheGainMarginTheSimulationShows) {
  const sim::Scenario s = paper_scenario(PaperExperiment::kNoDisturbance);
  const Experiment x = make_experiment(s);
  const SampledLoopAnalysis a = analyse_sampled_loop(x, control::AbsmcDoGains{});
  ASSERT_TRUE(a.analysed) << a.not_analysed_reason;
  EXPECT_TRUE(a.stable());
  EXPECT_LT(a.worst_spectral_radius, 1.0);
  EXPECT_GT(a.worst_spectral_radius, 0.9);
  EXPECT_EQ(a.unstable_points, 0u);
  EXPECT_EQ(a.controller_states, control::AbsmcDo::kStateSize);
  // The differentiator's, unused in observer mode, and the measurement predictor's (off).
  EXPECT_EQ(a.inert_states, 2u + control::MeasurementPredictor::kStateSize);
  EXPECT_FALSE(a.held_switching.empty());
  EXPECT_GT(a.min_gain_margin_upper_dB, 0.5);
  EXPECT_LT(a.min_gain_margin_upper_dB, 2.0);
  EXPECT_GE(a.min_delay_margin_periods, 0);

  const double nominal = rmse_noise_free(s, control::AbsmcDoGains{});
  EXPECT_LT(nominal, 1e-4);
  const auto stronger_valve = [&](double factor) {
    sim::Scenario v = s;
    v.design_plant = v.plant;  // the controller keeps the nominal valve
    v.plant.valve.area_gradient_m *= factor;
    return rmse_noise_free(v, control::AbsmcDoGains{});
  };
  const double inside = stronger_valve(1.1);   // 20 log10(1.1) = 0.83 dB
  const double beyond = stronger_valve(1.3);   // 2.28 dB
  EXPECT_LT(inside, 3e-3);
  EXPECT_GT(beyond, 3e-3);
  EXPECT_GT(beyond, 3.0 * inside);
}

// The unstable case: the same gains at 500 Hz (the sensitivity study's control_rate effect).
// The simulated loop loses the reference (a limit cycle at the valve's limit); the analysis
// finds rho > 1 at the operating points where the command is not saturated.
TEST(SampledLoop, PaperGainsAt500HzAreUnstableAsTheSimulationIs) {
  sim::Scenario s = paper_scenario(PaperExperiment::kNoDisturbance);
  s.simulation.control_period_s = 2.0e-3;
  const Experiment x = make_experiment(s);
  const SampledLoopAnalysis a = analyse_sampled_loop(x, control::AbsmcDoGains{});
  ASSERT_TRUE(a.analysed) << a.not_analysed_reason;
  EXPECT_FALSE(a.stable());
  EXPECT_GT(a.unstable_points, 0u);
  EXPECT_GT(a.worst_spectral_radius, 1.02);
  EXPECT_TRUE(std::isnan(a.min_gain_margin_upper_dB));
  EXPECT_GT(rmse_noise_free(s, control::AbsmcDoGains{}), 3e-3);
}

// ARC-LESO adapts theta^ (regressor w) and delta^ (regressor w') from the one d^, and F^ on
// s(r'): at a frozen point a combination of theta^ and delta^ is conserved (eigenvalue exactly
// 1: measured 1 to twelve digits, left eigenvector -0.0675 theta^ - delta^, the ratio of the
// two adaptation gains at t = 0.194 s), which counted as an unstable mode at every point and
// hid every margin. Held as parameters (ControllerWithState's kAdaptiveStates), the default
// gains on the realistic 4.2.1 rig without the Stribeck dip give what the loop has: a spectral
// radius below 1 everywhere, +3.95 dB up and a 4-period delay margin
// (docs/controllers.md, "What `hydrosteer check gains` finds for it").
TEST(SampledLoop, ArcLesosAdaptiveEstimatesAreHeldAsParametersOfTheFrozenMap) {
  sim::Scenario s = realistic_scenario(PaperExperiment::kNoDisturbance);
  s.plant.load.static_friction_N = s.plant.load.coulomb_friction_N;  // no Stribeck dip
  const Experiment x = make_experiment(s);
  const SampledLoopAnalysis a = analyse_sampled_loop(x, control::ArcLesoGains{});
  ASSERT_TRUE(a.analysed) << a.not_analysed_reason;
  EXPECT_EQ(a.frozen_parameter_states, control::ArcLeso::kAdaptiveStates.size());
  EXPECT_EQ(a.unstable_points, 0u);
  EXPECT_LT(a.worst_spectral_radius, 1.0);
  EXPECT_GT(a.min_gain_margin_upper_dB, 3.0);
  EXPECT_LT(a.min_gain_margin_upper_dB, 5.0);
  EXPECT_EQ(a.min_delay_margin_periods, 4);
}

TEST(SampledLoop, MarginsOfAKnownScalarLoop) {
  // z+ = a z + b u, u = c z: rho(K) = |a - b c + K b c|. With a = 1, b c = -0.5: the loop is
  // stable for 0 < K < 4 (upper margin 20 log10 4 = 12.04 dB, no lower crossing above 1e-3
  // except K -> 0); one added period of delay gives z+ = z + b w, w+ = c z: the roots of
  // z^2 - z + 0.5 = 0 have modulus sqrt(0.5).
  LoopJacobian loop{Eigen::MatrixXd::Constant(1, 1, 0.5), Eigen::VectorXd::Constant(1, 1.0),
                    Eigen::RowVectorXd::Constant(1, -0.5)};
  EXPECT_NEAR(spectral_radius(loop.j), 0.5, 1e-12);
  EXPECT_NEAR(spectral_radius_with_gain(loop, 4.0), 1.0, 1e-12);
  EXPECT_NEAR(spectral_radius_with_gain(loop, 3.9), 0.95, 1e-12);
  EXPECT_NEAR(spectral_radius_with_delay(loop, 1), std::sqrt(0.5), 1e-12);
  // Inert coordinates (identity row and column, not read, not driven) are dropped.
  LoopJacobian padded{Eigen::MatrixXd::Identity(2, 2), Eigen::VectorXd::Zero(2),
                      Eigen::RowVectorXd::Zero(2)};
  padded.j(0, 0) = 0.5;
  padded.b[0] = 1.0;
  padded.c[0] = -0.5;
  std::size_t dropped = 0;
  const LoopJacobian kept = drop_inert_coordinates(padded, &dropped);
  EXPECT_EQ(dropped, 1u);
  EXPECT_NEAR(spectral_radius(kept.j), 0.5, 1e-12);
}

}  // namespace
}  // namespace hydrosteer::analysis
