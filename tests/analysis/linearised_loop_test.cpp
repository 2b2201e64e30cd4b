// The linearised loop as a state-space model: its loop gain's margin is the sampled-loop
// analysis' (the number check gains prints), computed another way (Nyquist crossings of
// L(e^{jwT}) instead of the spectral radius of A + K b c), and its responses are those of the
// one-period map it came from.
#include "hydrosteer/analysis/linearised_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/analysis/sampled_loop.hpp"

namespace hydrosteer::analysis {
namespace {

TEST(LinearisedLoop, MarginOfTheWorstPointsLoopGainIsTheSampledLoopAnalysisMargin) {
  const Experiment x = make_experiment(paper_scenario(PaperExperiment::kNoDisturbance));
  SampledLoopSettings settings;
  settings.keep_jacobians = true;
  const SampledLoopAnalysis a = analyse_sampled_loop(x, control::AbsmcDoGains{}, settings);
  ASSERT_TRUE(a.stable());
  ASSERT_EQ(a.jacobians.size(), a.points.size());
  const LinearisedLoop loop = worst_margin_loop(a);
  ASSERT_TRUE(loop.linearised) << loop.not_linearised_reason;
  const LoopMargins m = loop_margins(loop.open_loop_at_command);
  std::cout << "analysis " << a.min_gain_margin_upper_dB << " dB; loop gain " << m.gain_margin_dB
            << " dB at " << m.phase_crossover_Hz << " Hz; phase margin " << m.phase_margin_deg
            << " deg at " << m.gain_crossover_Hz << " Hz\n";
  EXPECT_NEAR(m.gain_margin_dB, a.min_gain_margin_upper_dB, 0.01);
  // The closed loop with the gain at its margin has an eigenvalue on the unit circle.
  const double k = std::pow(10.0, m.gain_margin_dB / 20.0);
  const StateSpaceModel& open = loop.open_loop_at_command;
  const Eigen::MatrixXd at_margin = open.a - k * open.b * open.c;
  EXPECT_NEAR(spectral_radius(at_margin), 1.0, 1e-6);
  // Names: the plant's states first, then the controller's; the open loop is SISO.
  EXPECT_EQ(loop.closed_loop.state_names.front(), "position_m");
  EXPECT_EQ(loop.open_loop_at_command.b.cols(), 1);
  EXPECT_EQ(loop.open_loop_at_command.c.rows(), 1);
}

// A proportional loop on an ideal rig: the rest model's command row is -k_p on the position
// and +k_p on the reference (its direct feedthrough), and the static response of position per
// reference is 1 (the valve integrates).
TEST(LinearisedLoop, ProportionalLoopAtRestHasTheGainInItsCommandRowAndUnitStaticTracking) {
  sim::Scenario s;
  s.sensors.ideal = true;
  control::ProportionalGains gains;
  gains.proportional_V_per_m = 400.0;
  s.controller = gains;
  const Experiment x = make_experiment(s);
  const LinearisedLoop loop = linearise_at_rest(x, &s.controller);
  ASSERT_TRUE(loop.linearised) << loop.not_linearised_reason;
  const StateSpaceModel& m = loop.closed_loop;
  const Eigen::Index command = m.output_index("command_V");
  const Eigen::Index reference = m.input_index("reference_position_m");
  ASSERT_GE(command, 0);
  ASSERT_GE(reference, 0);
  EXPECT_NEAR(m.c(command, 0), -400.0, 1e-4 * 400.0);
  EXPECT_NEAR(m.d(command, reference), 400.0, 1e-4 * 400.0);
  const std::complex<double> h = reference_response(m, "position_m", 1e-3);
  EXPECT_NEAR(std::abs(h), 1.0, 1e-4);
  // The loop opened at the command: L = -c (zI - A + bc)^-1 b has a pole at z = 1 (the
  // valve-cylinder integrates the flow), so its gain grows without bound towards 0 Hz.
  EXPECT_GT(std::abs(command_response(loop.open_loop_at_command, "minus_command_V", 1e-3)), 1e3);
}

// A loop unstable at its equilibrium has no small-signal response: ARC-LESO with its observer
// at 400 rad/s and its model set for the paper's rig (static valve, no latency) destabilises the
// hydraulic resonance at null (the sampled-loop analysis at rest: rho = 1.054 per period; a
// simulated 10 nm offset grows by the same factor), and from rest it runs into a 112 Hz, 1 mm
// limit cycle in which the valve's opening damps the resonance. The state after settle_s is a
// point of that cycle (the Jacobian there has rho = 0.954: a stable-looking loop that is not
// the one at rest), so the rest linearisation refuses it and says why. With the default
// 200 rad/s observer the same loop is stable at rest and is linearised.
TEST(LinearisedLoop, ALoopUnstableAtRestIsNotLinearisedInItsLimitCycle) {
  sim::Scenario s = paper_scenario(PaperExperiment::kNoDisturbance);
  control::ArcLesoGains arc;
  arc.spool_bandwidth_rad_per_s = 0.0;
  arc.latency_periods = 0;
  ASSERT_TRUE(linearise_at_rest(make_experiment(s), &(s.controller = arc)).linearised);
  arc.observer_bandwidth_rad_per_s = 400.0;
  s.controller = arc;
  // Near rest: a 1e-12 m reference for 0.1 s (the perturbation grows 190-fold, still ~1e-10 m).
  s.reference = sim::SineReference{1.0e-12, 1.0, 0.0, s.simulation.initial_position_m};
  s.simulation.duration_s = 0.1;
  const SampledLoopAnalysis a = analyse_sampled_loop(make_experiment(s), arc);
  ASSERT_FALSE(a.points.empty());
  double lowest = 1e9;
  for (const auto& p : a.points) lowest = std::min(lowest, p.spectral_radius);
  std::cout << "ARC-LESO at rest on the paper's rig: spectral radius >= " << lowest << "\n";
  EXPECT_GT(lowest, 1.03);
  const LinearisedLoop loop = linearise_at_rest(make_experiment(s), &s.controller);
  std::cout << loop.not_linearised_reason << "\n";
  EXPECT_FALSE(loop.linearised);
  EXPECT_NE(loop.not_linearised_reason.find("does not stay at rest"), std::string::npos);
}

}  // namespace
}  // namespace hydrosteer::analysis
