// The frequency response of the nonlinear simulation against what is known independently: the
// analytic second-order spool, the hydraulic natural frequency of model::assess_plant (docs/
// model.md 7.2), and the linearised loop (a different computation: finite differences of the
// one-period map, then C (zI - A)^-1 B) at small amplitude.
#include "hydrosteer/analysis/frequency_response.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <iostream>
#include <numbers>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/model/feasibility.hpp"

namespace hydrosteer::analysis {
namespace {

constexpr double kPi = std::numbers::pi;

/// The Table 1 spool: x_v / (k_xv u) = w^2 / (w^2 - W^2 + 2 j zeta w W).
std::complex<double> spool(double frequency_Hz, double wn = 150.0, double zeta = 0.7) {
  const double w = 2.0 * kPi * frequency_Hz;
  return wn * wn / std::complex<double>(wn * wn - w * w, 2.0 * zeta * wn * w);
}

double bisect(const std::function<double(double)>& f, double a, double b) {
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (a + b);
    ((f(a) > 0.0) == (f(m) > 0.0) ? a : b) = m;
  }
  return 0.5 * (a + b);
}

double db(std::complex<double> h) { return 20.0 * std::log10(std::abs(h)); }

void print_curve(const ResponseCurve& c) {
  std::cout << c.label << ": low-frequency gain " << c.features.low_frequency_gain_dB
            << " dB, -3 dB at " << c.features.minus_3dB_Hz << " Hz, -90 deg at "
            << c.features.minus_90deg_Hz << " Hz, resonance peak " << c.features.resonance_peak_dB
            << " dB at " << c.features.peak_Hz << " Hz\n";
}

sim::Scenario table1_spool() {
  sim::Scenario s;  // the built-in nominal
  s.plant.valve.dynamics = model::ValveDynamics::kSecondOrder;
  return s;
}

FrequencyResponseRequest valve_request(std::vector<double> amplitudes) {
  FrequencyResponseRequest q;
  q.what = ResponseKind::kValve;
  q.amplitudes = std::move(amplitudes);
  q.from_Hz = 1.0;
  q.to_Hz = 100.0;
  q.points = 40;
  q.threads = 2;
  return q;
}

// The done-when case: the Table 1 spool (second order, 150 rad/s, damping 0.7) at 5 %
// amplitude. -90 degrees is at w_n = 23.87 Hz; the 3 dB drop below the 1 Hz gain at 24.08 Hz
// (24.11 Hz for the half-power 3.01 dB). Every point lies on the analytic curve.
TEST(FrequencyResponse, Table1SpoolAtFivePercentIsTheAnalyticSecondOrder) {
  const auto r = measure_frequency_response(make_experiment(table1_spool()), nullptr,
                                            valve_request({0.05}));
  ASSERT_EQ(r.curves.size(), 1u);
  const ResponseCurve& c = r.curves.front();
  print_curve(c);
  const double w90 = 150.0 / (2.0 * kPi);
  const double low = db(spool(1.0));
  const double f3 = bisect([&](double f) { return db(spool(f)) - (low - 3.0); }, 10.0, 50.0);
  std::cout << "analytic: -90 deg at " << w90 << " Hz, -3 dB at " << f3 << " Hz\n";
  EXPECT_NEAR(c.features.minus_90deg_Hz, w90, 0.01 * w90);
  EXPECT_NEAR(c.features.minus_3dB_Hz, f3, 0.01 * f3);
  // Tighter than the 1 % asked: the refined crossings are within 0.05 %.
  EXPECT_NEAR(c.features.minus_90deg_Hz, w90, 5e-4 * w90);
  EXPECT_NEAR(c.features.minus_3dB_Hz, f3, 5e-4 * f3);
  double worst_dB = 0.0, worst_deg = 0.0;
  for (const auto& p : c.points) {
    ASSERT_TRUE(p.settled) << p.frequency_Hz;
    const std::complex<double> h = spool(p.frequency_Hz);
    worst_dB = std::max(worst_dB, std::abs(p.gain_dB - db(h)));
    worst_deg = std::max(worst_deg, std::abs(p.phase_deg - std::arg(h) * 180.0 / kPi));
  }
  std::cout << "largest difference to the analytic curve 1-100 Hz: " << worst_dB << " dB, "
            << worst_deg << " deg\n";
  EXPECT_LT(worst_dB, 0.01);
  EXPECT_LT(worst_deg, 0.05);
}

// Without a spool velocity limit (the default, plant.valve.spool_velocity_limit_m_per_s = 0)
// the model's spool is linear below its travel (eq. 3 with the second-order lag; no flow
// forces), so at 90 % its response is the 5 % one: the output says so (a change of 0.000 dB).
// With a limit the 90 % curve is lower (SpoolVelocityLimitLowersThe90PercentResponseAsTheSlewRatePredicts).
TEST(FrequencyResponse, TheModelSpoolIsAmplitudeIndependentBelowItsTravel) {
  auto q = valve_request({0.05, 0.9});
  q.refine_crossings = false;
  const auto r = measure_frequency_response(make_experiment(table1_spool()), nullptr, q);
  ASSERT_EQ(r.amplitude_effects.size(), 1u);
  const AmplitudeEffect& e = r.amplitude_effects.front();
  std::cout << "90 % against 5 %: largest gain change " << e.max_gain_change_dB << " dB, "
            << "-3 dB shift " << e.minus_3dB_shift_percent << " %\n";
  EXPECT_LT(std::abs(e.max_gain_change_dB), 1e-3);
  // The distortion of the small amplitude is the 12-bit D/A's quantisation (4.9 mV steps on a
  // 0.5 V sine); at 90 % it is 18 times smaller.
  EXPECT_GT(r.curves[0].points[0].distortion, 5.0 * r.curves[1].points[0].distortion);
}

// The Table 1 spool with a velocity limit v_max = 0.4 m/s (valve::spool_rates). The slew-rate
// argument: a spool sine of amplitude X at w needs the peak velocity w |G(jw)| X (G the second
// order). Below v_max the limit never acts, so the 90 % curve is the 5 % one; above it the spool
// slews, and any periodic x(t) with |x'| <= v_max has a fundamental of at most 4 v_max / (pi w)
// (b_1 = (2/T) integral x sin wt dt = (2/(w T)) integral x' cos wt dt <= 4 v_max / (pi w); the
// triangle wave attains it), so the gain is at most 4 v_max / (pi w X), and while the spool slews
// for most of the period (w |G| X >= 1.3 v_max) it is that triangle's within 20 % (the rest is
// the second order's turn-around). The 5 % curve (40 mm/s at most) is the analytic second
// order's. The 90 % -3 dB frequency is below the bound's crossing f_slew = 4 v_max / (pi 2 pi X
// 10^(-3/20)) = 17.0 Hz and within 15 % of it.
TEST(FrequencyResponse, SpoolVelocityLimitLowersThe90PercentResponseAsTheSlewRatePredicts) {
  sim::Scenario s = table1_spool();
  const double v_max = 0.4;
  s.plant.valve.spool_velocity_limit_m_per_s = v_max;
  auto q = valve_request({0.05, 0.9});
  q.refine_crossings = false;
  const auto r = measure_frequency_response(make_experiment(s), nullptr, q);
  ASSERT_EQ(r.curves.size(), 2u);
  const ResponseCurve& small = r.curves[0];
  const ResponseCurve& large = r.curves[1];
  ASSERT_EQ(small.points.size(), large.points.size());
  const double travel = s.plant.valve.max_spool_travel_m;
  const double X = 0.9 * travel;  // the 90 % sine's spool amplitude, m
  double worst_small_dB = 0.0, worst_below_dB = 0.0;
  double lowest_ratio = 1.0, highest_ratio = 0.0;
  int slewing = 0;
  for (std::size_t i = 0; i < large.points.size(); ++i) {
    const ResponsePoint& p5 = small.points[i];
    const ResponsePoint& p90 = large.points[i];
    ASSERT_TRUE(p90.settled) << p90.frequency_Hz;
    ASSERT_DOUBLE_EQ(p5.frequency_Hz, p90.frequency_Hz);
    const double w = 2.0 * kPi * p90.frequency_Hz;
    worst_small_dB = std::max(worst_small_dB, std::abs(p5.gain_dB - db(spool(p5.frequency_Hz))));
    const double needed = w * std::abs(spool(p90.frequency_Hz)) * X / v_max;  // per v_max
    const double gain = p90.gain / r.signals.reference_gain;                  // x_v / (k_xv u)
    const double bound = 4.0 * v_max / (kPi * w * X);
    EXPECT_LE(gain, bound * (1.0 + 1e-6)) << p90.frequency_Hz;
    if (needed < 0.95)
      worst_below_dB = std::max(worst_below_dB, std::abs(p90.gain_dB - p5.gain_dB));
    if (needed >= 1.3) {
      ++slewing;
      EXPECT_LT(p90.gain_dB, p5.gain_dB - 0.5) << p90.frequency_Hz;
      lowest_ratio = std::min(lowest_ratio, gain / bound);
      highest_ratio = std::max(highest_ratio, gain / bound);
    }
  }
  const double f_slew = 4.0 * v_max / (kPi * 2.0 * kPi * X * std::pow(10.0, -3.0 / 20.0));
  std::cout << "5 % against the analytic second order: " << worst_small_dB << " dB; 90 % against "
            << "5 % where the sine needs < 0.95 v_max: " << worst_below_dB << " dB; where it "
            << "needs >= 1.3 v_max (" << slewing << " points) the gain is " << lowest_ratio
            << " to " << highest_ratio << " of the slew bound 4 v_max / (pi w X)\n";
  print_curve(small);
  print_curve(large);
  std::cout << "slew estimate of the 90 % -3 dB point " << f_slew
            << " Hz; amplitude effect: " << r.amplitude_effects.front().max_gain_change_dB
            << " dB, -3 dB shift " << r.amplitude_effects.front().minus_3dB_shift_percent << " %\n";
  EXPECT_LT(worst_small_dB, 0.01);
  EXPECT_LT(worst_below_dB, 1e-3);
  EXPECT_GE(slewing, 10);
  EXPECT_GT(lowest_ratio, 0.8);
  EXPECT_LE(large.features.minus_3dB_Hz, f_slew);
  EXPECT_GT(large.features.minus_3dB_Hz, 0.85 * f_slew);
  // The output states the difference: the largest gain change and the -3 dB frequency's shift.
  ASSERT_EQ(r.amplitude_effects.size(), 1u);
  const AmplitudeEffect& e = r.amplitude_effects.front();
  EXPECT_LT(e.max_gain_change_dB, -3.0);
  EXPECT_NEAR(e.minus_3dB_shift_percent,
              100.0 * (large.features.minus_3dB_Hz / small.features.minus_3dB_Hz - 1.0), 1e-9);
  EXPECT_LT(e.minus_3dB_shift_percent, -25.0);
}

// The actuator (valve, cylinder, 100 kg, open loop): its velocity response is second order
// about the hydraulic natural frequency, whose -90 degree point is check's 765 rad/s
// (121.8 Hz); larger amplitudes open the valve further from null, where its flow-pressure
// coefficient damps the resonance: the peak falls.
TEST(FrequencyResponse, ActuatorGivesTheHydraulicNaturalFrequencyAndItsAmplitudeDependence) {
  const sim::Scenario s;  // the paper's rig, static valve
  FrequencyResponseRequest q;
  q.what = ResponseKind::kActuator;
  q.amplitudes = {0.05, 0.9};
  q.from_Hz = 10.0;
  q.to_Hz = 300.0;
  q.threads = 2;
  const auto r = measure_frequency_response(make_experiment(s), nullptr, q);
  const double wh_Hz = model::assess_plant(s.plant).hydraulic_natural_frequency_rad_per_s / (2.0 * kPi);
  for (const auto& c : r.curves) print_curve(c);
  std::cout << "check's hydraulic natural frequency " << wh_Hz << " Hz; damping from the peak "
            << r.curves[0].features.damping_ratio << " (5 %), " << r.curves[1].features.damping_ratio
            << " (90 %)\n";
  EXPECT_NEAR(r.curves[0].features.natural_frequency_Hz, wh_Hz, 0.02 * wh_Hz);
  EXPECT_NEAR(r.curves[0].features.natural_frequency_Hz, wh_Hz, 0.002 * wh_Hz);
  EXPECT_GT(r.curves[0].features.resonance_peak_dB, 15.0);
  EXPECT_LT(r.curves[1].features.resonance_peak_dB, r.curves[0].features.resonance_peak_dB - 3.0);
  EXPECT_GT(r.curves[1].features.damping_ratio, r.curves[0].features.damping_ratio);
  // The linearised actuator at rest (valve at null: no flow-pressure damping) peaks highest.
  ASSERT_TRUE(r.linearised_curve.has_value());
  EXPECT_NEAR(r.linearised_curve->features.minus_90deg_Hz, wh_Hz, 0.002 * wh_Hz);
  EXPECT_GT(r.linearised_curve->features.resonance_peak_dB, r.curves[0].features.resonance_peak_dB);
}

// The done-when small-signal check: PID on the paper's rig (its sensors: 16-bit A/D, 12-bit D/A;
// noise off), 1 % of the half stroke (0.8 mm): the nonlinear stepped sine and the linearised
// loop agree within 0.5 dB and 5 degrees up to the -3 dB frequency.
TEST(FrequencyResponse, ClosedLoopAtSmallAmplitudeAgreesWithTheLinearisedLoop) {
  sim::Scenario s = paper_scenario(PaperExperiment::kNoDisturbance);
  s.controller = control::PidGains{};
  FrequencyResponseRequest q;
  q.what = ResponseKind::kClosedLoop;
  q.amplitudes = {0.01};
  q.from_Hz = 0.5;
  q.to_Hz = 50.0;
  q.threads = 2;
  const auto r = measure_frequency_response(make_experiment(s), nullptr, q);
  ASSERT_TRUE(r.linearised.linearised) << r.linearised.not_linearised_reason;
  ASSERT_TRUE(r.linearised_curve.has_value());
  print_curve(r.curves[0]);
  print_curve(*r.linearised_curve);
  std::cout << "largest difference up to -3 dB: " << r.linear_max_gain_difference_dB << " dB, "
            << r.linear_max_phase_difference_deg << " deg\n";
  EXPECT_LT(r.linear_max_gain_difference_dB, 0.5);
  EXPECT_LT(r.linear_max_phase_difference_deg, 5.0);
  EXPECT_GT(r.curves[0].features.minus_3dB_Hz, 5.0);
  EXPECT_NEAR(r.curves[0].features.minus_3dB_Hz, r.linearised_curve->features.minus_3dB_Hz,
              0.02 * r.linearised_curve->features.minus_3dB_Hz);
  for (const auto& p : r.curves[0].points) EXPECT_TRUE(p.settled) << p.frequency_Hz;
}

// ARC-LESO as the report runs it on the paper's rig (default gains, its model set for a static
// valve and no latency), ideal sensors. Its adaptation law g' = gamma w d^ / (w0^2 + w^2) is
// normalised: for a reference velocity |w| = 2 pi f A well above w0 = 0.02 m/s its rate no longer
// falls with the amplitude, so the estimate moves under the test signal while the rest
// linearisation (w = 0) has it frozen. Small amplitude for this law means 2 pi f A << w0: at
// 0.025 % (20 um, 2 pi f A <= 0.28 w0 up to 45 Hz) the curves agree; at the report's 0.25 %
// they part above 2 pi f A = w0 (16 Hz), and with the adaptation switched off they agree again
// at 0.25 % to 62 Hz: the linearisation misses nothing but the (second-order) adaptation.
// The extra-lag estimate (issue 24) is a second adaptation, on the regressor w' normalised by
// a_0 = 0.5 m/s^2: measured, at 0.025 % it leaves the curves within 0.02 dB up to 10 Hz
// ((2 pi f)^2 A = 0.08 m/s^2) and parts them by 3.3 dB at 45 Hz (1.6 m/s^2); so the checks of
// the gain adaptation above hold it off (lag_adaptation_rate_per_s = 0), and the last two
// checks switch it back on.
TEST(FrequencyResponse, ArcLesoAgreesWithItsLinearisationWhereItsAdaptationIsSmall) {
  sim::Scenario s = paper_scenario(PaperExperiment::kNoDisturbance);
  s.sensors.ideal = true;
  control::ArcLesoGains arc;
  arc.spool_bandwidth_rad_per_s = 0.0;
  arc.latency_periods = 0;
  arc.lag_adaptation_rate_per_s = 0.0;  // switched on for the last two sweeps
  const auto sweep = [&](const control::ArcLesoGains& gains, double amplitude, double to_Hz) {
    s.controller = gains;
    FrequencyResponseRequest q;
    q.what = ResponseKind::kClosedLoop;
    q.amplitudes = {amplitude};
    q.from_Hz = 0.5;
    q.to_Hz = to_Hz;
    q.points = 16;
    q.refine_crossings = false;
    q.threads = 2;
    const auto r = measure_frequency_response(make_experiment(s), nullptr, q);
    EXPECT_TRUE(r.linearised.linearised) << r.linearised.not_linearised_reason;
    EXPECT_TRUE(std::isnan(r.curves[0].features.minus_3dB_Hz));  // the whole range is compared
    std::cout << amplitude * 100.0 << " % to " << to_Hz << " Hz, adaptation "
              << gains.adaptation_rate_per_s << " 1/s: " << r.linear_max_gain_difference_dB
              << " dB, " << r.linear_max_phase_difference_deg << " deg\n";
    return std::pair{r.linear_max_gain_difference_dB, r.linear_max_phase_difference_deg};
  };
  const auto [small_dB, small_deg] = sweep(arc, 0.00025, 45.0);
  EXPECT_LT(small_dB, 0.5);
  EXPECT_LT(small_deg, 5.0);
  const auto [report_dB, report_deg] = sweep(arc, 0.0025, 62.0);
  EXPECT_GT(report_dB, 2.0);  // the report's amplitude, where the adaptation moves
  control::ArcLesoGains frozen = arc;
  frozen.adaptation_rate_per_s = 0.0;
  const auto [frozen_dB, frozen_deg] = sweep(frozen, 0.0025, 62.0);
  EXPECT_LT(frozen_dB, 0.5);
  EXPECT_LT(frozen_deg, 5.0);
  (void)report_deg;
  control::ArcLesoGains with_lag = arc;
  with_lag.lag_adaptation_rate_per_s = control::ArcLesoGains{}.lag_adaptation_rate_per_s;
  const auto [lag_dB, lag_deg] = sweep(with_lag, 0.00025, 10.0);
  EXPECT_LT(lag_dB, 0.5);
  EXPECT_LT(lag_deg, 5.0);
  const auto [lag_fast_dB, lag_fast_deg] = sweep(with_lag, 0.00025, 45.0);
  EXPECT_GT(lag_fast_dB, 1.0);  // above (2 pi f)^2 A = a_0 (25 Hz) the lag estimate moves
  (void)lag_fast_deg;
}

// The realistic rig (second-order spool, one period of sensor latency, seal friction of 300 N
// Coulomb / 450 N breakaway) with the PID gains the realistic protocol tunes (reproduce --quick:
// K_p 2792 V/m, K_i 5e4 V/(m s), K_d 1e-3 V s/m). With the friction the small-signal check
// fails (7.5 dB, 109 deg at 0.25 %): the linearisation at rest takes the tanh(v / 1 mm/s) of the
// friction law as a damping of 3e5 N s/m, 53 times the viscous one, which the moving piston does
// not see (the nonlinear -3 dB point moves by 1.5 % when the friction is removed, the linearised
// one by 22 %). Without the friction the curves agree: the latency and the spool are exact in
// the linearised loop, and friction is the whole difference.
TEST(FrequencyResponse, RealisticRigAgreesWithItsLinearisationOnceFrictionIsRemoved) {
  sim::Scenario s = realistic_scenario(PaperExperiment::kNoDisturbance);
  control::PidGains pid;
  pid.proportional_V_per_m = 2792.4683499541043;
  pid.integral_V_per_m_s = 5.0e4;
  pid.derivative_V_s_per_m = 1.0e-3;
  s.controller = pid;
  FrequencyResponseRequest q;
  q.what = ResponseKind::kClosedLoop;
  q.amplitudes = {0.0025};
  q.from_Hz = 0.5;
  q.to_Hz = 50.0;
  q.points = 12;
  q.refine_crossings = false;
  q.threads = 2;
  const auto with_friction = measure_frequency_response(make_experiment(s), nullptr, q);
  s.plant.load.coulomb_friction_N = 0.0;
  s.plant.load.static_friction_N = 0.0;
  const auto without = measure_frequency_response(make_experiment(s), nullptr, q);
  ASSERT_TRUE(with_friction.linearised.linearised)
      << with_friction.linearised.not_linearised_reason;
  ASSERT_TRUE(without.linearised.linearised) << without.linearised.not_linearised_reason;
  std::cout << "realistic PID, 0.25 %: with friction "
            << with_friction.linear_max_gain_difference_dB << " dB, "
            << with_friction.linear_max_phase_difference_deg << " deg; without "
            << without.linear_max_gain_difference_dB << " dB, "
            << without.linear_max_phase_difference_deg << " deg\n";
  print_curve(with_friction.curves[0]);
  print_curve(*with_friction.linearised_curve);
  print_curve(without.curves[0]);
  print_curve(*without.linearised_curve);
  EXPECT_GT(with_friction.linear_max_gain_difference_dB, 3.0);
  EXPECT_LT(without.linear_max_gain_difference_dB, 0.5);
  EXPECT_LT(without.linear_max_phase_difference_deg, 5.0);
  // The nonlinear loop barely notices the friction at this amplitude; its linearisation does.
  EXPECT_NEAR(with_friction.curves[0].features.minus_3dB_Hz,
              without.curves[0].features.minus_3dB_Hz,
              0.05 * without.curves[0].features.minus_3dB_Hz);
  EXPECT_LT(with_friction.linearised_curve->features.minus_3dB_Hz,
            0.9 * without.linearised_curve->features.minus_3dB_Hz);
}

// The force columns of the linearised loop (the force's Taylor terms over the period) against
// the nonlinear compliance. Ideal sensors: below the 16-bit A/D's 7.6 um step the real loop
// cannot see a displacement, so this checks the linearisation, not the quantised loop. No
// external leakage: with it the rest is no equilibrium (a closed, critically centred valve lets
// the chambers drain with V_t / (2 beta C_ep) = 44 s, and a force too small to open the valve
// measures a drifting, kinked loop: 1.2 dB off at 1 Hz with C_ep = 1e-14).
TEST(FrequencyResponse, CompliancePerForceAgreesWithTheLinearisedLoop) {
  sim::Scenario s = paper_scenario(PaperExperiment::kNoDisturbance);
  s.controller = control::PidGains{};
  s.sensors.ideal = true;
  s.actuator.dac_bits = 0;
  s.plant.cylinder.external_leakage_m3_per_s_Pa = 0.0;
  FrequencyResponseRequest q;
  q.what = ResponseKind::kDisturbance;
  // 5.4 N: small enough that the resonance stays linear (at 1 %, 540 N, the piston's 0.2 m/s
  // open the valve far from null, and its flow-pressure coefficient damps the peak by 2.6 dB).
  q.amplitudes = {1e-4};
  q.from_Hz = 1.0;
  q.to_Hz = 200.0;
  q.points = 30;
  q.threads = 2;
  const auto r = measure_frequency_response(make_experiment(s), nullptr, q);
  ASSERT_TRUE(r.linearised_curve.has_value());
  double worst_dB = 0.0, worst_deg = 0.0;
  for (std::size_t i = 0; i < r.curves[0].points.size(); ++i) {
    const auto& a = r.curves[0].points[i];
    const auto& b = r.linearised_curve->points[i];
    worst_dB = std::max(worst_dB, std::abs(a.gain_dB - b.gain_dB));
    worst_deg = std::max(worst_deg, std::abs(a.phase_deg - b.phase_deg));
  }
  std::cout << "peak compliance " << r.curves[0].features.peak_gain_dB << " dB re 1 m/N at "
            << r.curves[0].features.peak_Hz << " Hz; largest difference 1-200 Hz " << worst_dB
            << " dB, " << worst_deg << " deg\n";
  EXPECT_LT(worst_dB, 0.5);
  EXPECT_LT(worst_deg, 5.0);
}

// The multisine (one run, FFTW, periods averaged) measures the same loop as the stepped sine:
// its lines lie on its period's bins (within half a bin of the stepped frequencies), and both
// agree with the linearised loop at their own frequencies.
TEST(FrequencyResponse, MultisineAgreesWithTheSteppedSine) {
  sim::Scenario s = paper_scenario(PaperExperiment::kNoDisturbance);
  s.controller = control::PidGains{};
  FrequencyResponseRequest q;
  q.what = ResponseKind::kClosedLoop;
  q.amplitudes = {0.01};
  q.from_Hz = 0.5;
  q.to_Hz = 50.0;
  q.points = 30;
  q.refine_crossings = false;
  q.threads = 2;
  const Experiment x = make_experiment(s);
  const auto stepped = measure_frequency_response(x, nullptr, q);
  q.excitation = Excitation::kMultisine;
  const auto multi = measure_frequency_response(x, nullptr, q);
  const auto& a = stepped.curves[0];
  const auto& b = multi.curves[0];
  print_curve(a);
  print_curve(b);
  ASSERT_EQ(a.points.size(), b.points.size());
  const double bin = b.points[1].frequency_Hz - b.points[0].frequency_Hz;  // >= one bin
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_LE(std::abs(b.points[i].frequency_Hz - a.points[i].frequency_Hz), 0.5 * bin + 1e-9);
    EXPECT_TRUE(b.points[i].settled) << b.points[i].frequency_Hz;
  }
  std::cout << "against the linearised loop up to -3 dB: stepped " << stepped.linear_max_gain_difference_dB
            << " dB, " << stepped.linear_max_phase_difference_deg << " deg; multisine "
            << multi.linear_max_gain_difference_dB << " dB, " << multi.linear_max_phase_difference_deg
            << " deg\n";
  EXPECT_LT(multi.linear_max_gain_difference_dB, 0.5);
  EXPECT_LT(multi.linear_max_phase_difference_deg, 5.0);
  EXPECT_NEAR(b.features.minus_3dB_Hz, a.features.minus_3dB_Hz, 0.01 * a.features.minus_3dB_Hz);
  EXPECT_NEAR(b.features.resonance_peak_dB, a.features.resonance_peak_dB, 0.2);
}

TEST(FrequencyResponse, RequestsOutsideWhatCanBeMeasuredAreRefusedWithTheOption) {
  const sim::Scenario s;
  FrequencyResponseRequest q;
  q.to_Hz = 450.0;  // above 0.4 / T at 1 kHz
  auto errors = validate(q, s);
  ASSERT_FALSE(errors.empty());
  EXPECT_NE(errors.front().find("--to"), std::string::npos) << errors.front();
  q = {};
  q.amplitudes = {0.05, 1.5};
  errors = validate(q, s);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors.front().find("--amplitude 1.5"), std::string::npos) << errors.front();
  EXPECT_THROW((void)measure_frequency_response(make_experiment(s), nullptr, q),
               std::invalid_argument);
  for (const auto name : kResponseKindNames) {
    EXPECT_EQ(to_string(*parse_response_kind(name)), name);
  }
  EXPECT_FALSE(parse_response_kind("closed_loop").has_value());
}

}  // namespace
}  // namespace hydrosteer::analysis
