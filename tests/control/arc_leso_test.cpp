// ARC-LESO (control/arc_leso.hpp): each part of the design is pinned by a run in which it
// matters -- the latency prediction, the spool-lag inversion, the gain adaptation -- plus the
// dropped-sample behaviour and the LESO's pole placement.
//
// The rig of these runs: the default plant with the spool as Table 1's 150 rad/s second-order
// lag, sensors one period late (delay_samples = 1) and noise-free so that what is measured is
// the controller's deterministic error, the paper's 20 mm 1 Hz feasible sine.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "closed_loop_support.hpp"
#include "hydrosteer/control/arc_leso.hpp"

namespace hydrosteer::control {
namespace {

constexpr double kPeriod = 1.0e-3;

model::PlantParameters dynamic_valve_plant() {
  model::PlantParameters p;
  p.valve.dynamics = model::ValveDynamics::kSecondOrder;
  return p;
}

struct LoopOptions {
  model::PlantParameters plant = dynamic_valve_plant();
  model::PlantParameters design{};  // the paper's nominal model: the spool is in the gains
  int sensor_delay = 1;
  double actuator_delay_s = 0.0;
  double pressure1_offset_Pa = 0.0;  ///< the transducers' biases
  double pressure2_offset_Pa = 0.0;
  sim::Disturbance disturbance{};
  ArcLesoGains gains{};  // the defaults: Table 1's spool, one period of latency
};

struct LoopResult {
  double rms_error_m = 0.0;
  double max_abs_error_m = 0.0;
  double final_gain_estimate = 0.0;
  double final_extra_lag_s = 0.0;
  double final_pressure_offset_Pa = 0.0;
  double final_supply_estimate_Pa = 0.0;
  double final_friction_estimate_N = 0.0;
  bool ok = false;
};

LoopResult run_loop(const LoopOptions& o) {
  sim::SimulationSettings settings;
  settings.duration_s = 4.0;
  sim::SensorParameters sensors;
  for (sim::ChannelParameters* c : {&sensors.position, &sensors.pressure1, &sensors.pressure2}) {
    c->noise_std = 0.0;
    c->adc_bits = 0;
    c->delay_samples = o.sensor_delay;
  }
  sensors.pressure1.min_value = sensors.pressure2.min_value = -1.0e6;
  sensors.pressure1.max_value = sensors.pressure2.max_value = 3.0e7;
  sensors.pressure1.offset = o.pressure1_offset_Pa;
  sensors.pressure2.offset = o.pressure2_offset_Pa;
  sim::ActuatorParameters actuator;
  actuator.delay_s = o.actuator_delay_s;
  sim::Simulator simulator(model::Plant(o.plant), sim::SineReference{0.02, 1.0, 0.0, 0.0},
                           o.disturbance, sensors, actuator, settings);
  AnyController controller = make_controller(o.gains, o.design, kPeriod);
  testing::TrackingRecorder recorder;
  const sim::RunResult result = sim::run_closed_loop(simulator, controller, recorder);
  const testing::TrackingStats stats = recorder.finish();
  LoopResult r;
  r.ok = result.ok();
  r.rms_error_m = stats.rms_error_m;
  r.max_abs_error_m = stats.max_abs_error_m;
  r.final_gain_estimate = std::get<ArcLeso>(controller).signals()[4];
  r.final_extra_lag_s = std::get<ArcLeso>(controller).signals()[10];
  r.final_pressure_offset_Pa = std::get<ArcLeso>(controller).signals()[11];
  r.final_supply_estimate_Pa = std::get<ArcLeso>(controller).signals()[12];
  r.final_friction_estimate_N = std::get<ArcLeso>(controller).signals()[13];
  return r;
}

TEST(ArcLeso, TracksTheRealisticLoopToWithinMicrometres) {
  const LoopResult r = run_loop({});
  ASSERT_TRUE(r.ok);
  RecordProperty("rms_error_um", std::to_string(r.rms_error_m * 1e6));
  RecordProperty("max_abs_error_um", std::to_string(r.max_abs_error_m * 1e6));
  // The deterministic error left by the feedforward (flow model, spool inversion, prediction)
  // on a 126 mm/s sine: measured 0.44 um RMS, 0.92 um peak (of a 20 mm amplitude).
  EXPECT_LT(r.rms_error_m, 1.5e-6);
  EXPECT_LT(r.max_abs_error_m, 4.0e-6);
}

TEST(ArcLeso, PredictingThroughTheLatencyMatters) {
  LoopOptions unaware;
  unaware.gains.latency_periods = 0;  // the sample is one period old, the law thinks it is new
  const LoopResult aware = run_loop({});
  const LoopResult naive = run_loop(unaware);
  ASSERT_TRUE(aware.ok && naive.ok);
  RecordProperty("aware_rms_um", std::to_string(aware.rms_error_m * 1e6));
  RecordProperty("naive_rms_um", std::to_string(naive.rms_error_m * 1e6));
  EXPECT_LT(10.0 * aware.rms_error_m, naive.rms_error_m);  // measured: 0.44 vs 89 um
}

TEST(ArcLeso, InvertingTheSpoolLagMatters) {
  LoopOptions static_design;
  static_design.gains.spool_bandwidth_rad_per_s = 0.0;  // no lead, no spool model
  // (the extra-lag adaptation, on by default, recovers part of the missing lead: 1600 um
  // without it)
  const LoopResult aware = run_loop({});
  const LoopResult naive = run_loop(static_design);
  ASSERT_TRUE(aware.ok && naive.ok);
  RecordProperty("aware_rms_um", std::to_string(aware.rms_error_m * 1e6));
  RecordProperty("naive_rms_um", std::to_string(naive.rms_error_m * 1e6));
  EXPECT_LT(10.0 * aware.rms_error_m, naive.rms_error_m);  // measured: 0.44 vs 110 um
}

TEST(ArcLeso, AdaptationFindsTheVelocityGainOfALowerSupplyPressure) {
  // The plant runs at 80 % of the design supply pressure: its velocity gain is sqrt(0.8) =
  // 0.894 of the model's (less the small load-pressure term, which the model evaluates at the
  // same desired load pressure). The desired-trajectory adaptation must find it.
  LoopOptions o;
  o.plant.fluid.supply_pressure_Pa *= 0.8;
  o.gains.adaptation_rate_per_s = 20.0;
  const LoopResult r = run_loop(o);
  ASSERT_TRUE(r.ok);
  RecordProperty("gain_estimate", std::to_string(r.final_gain_estimate));
  EXPECT_NEAR(r.final_gain_estimate, std::sqrt(0.8), 0.02);
  LoopOptions frozen = o;
  frozen.gains.adaptation_rate_per_s = 0.0;
  EXPECT_NEAR(run_loop(frozen).final_gain_estimate, 1.0, 1e-12);
}

TEST(ArcLeso, PredictingToTheValveThroughAFractionalActuatorLatency) {
  // The latency on the other side: a fresh sample, the command reaching the valve 1.5 periods
  // after it is computed (the switch inside the period). The law that knows it predicts to
  // t_k + D_a and aims at the reference there; told nothing, it is late by D_a.
  LoopOptions late;
  late.sensor_delay = 0;
  late.actuator_delay_s = 1.5e-3;
  late.gains.latency_periods = 0;
  late.gains.actuator_latency_s = 1.5e-3;
  late.gains.lag_adaptation_rate_per_s = 0.0;  // the prediction alone
  // Gains of the noise-limited kind a robust tuning picks (k_p 7 /s, omega_o 40 rad/s): the
  // default 200 rad/s observer would absorb the missing 1.5 ms as a disturbance.
  late.gains.position_gain_per_s = 7.0;
  late.gains.observer_bandwidth_rad_per_s = 40.0;
  LoopOptions unaware = late;
  unaware.gains.actuator_latency_s = 0.0;
  const LoopResult aware = run_loop(late);
  const LoopResult naive = run_loop(unaware);
  ASSERT_TRUE(aware.ok && naive.ok);
  RecordProperty("aware_rms_um", std::to_string(aware.rms_error_m * 1e6));
  RecordProperty("naive_rms_um", std::to_string(naive.rms_error_m * 1e6));
  // Measured: 2.3 um against 39 um RMS.
  EXPECT_LT(aware.rms_error_m, 4.0e-6);
  EXPECT_LT(10.0 * aware.rms_error_m, naive.rms_error_m);
}

TEST(ArcLeso, TheExtraLagAdaptsToASlowerSpoolAndALongerLatency) {
  // The rig's spool is 100 rad/s, damping 1.0, and its actuator latency 2 ms; the law's model
  // has Table 1's 150 rad/s, 0.7 and 1 ms. The low-frequency lag of the plant is
  // 2 zeta / omega + D_a = 22 ms against the model's 10.3 ms: the extra lag must go to the
  // difference, 11.7 ms, and take the error with it.
  LoopOptions o;
  o.plant.valve.natural_frequency_rad_per_s = 100.0;
  o.plant.valve.damping_ratio = 1.0;
  o.sensor_delay = 0;
  o.actuator_delay_s = 2.0e-3;
  o.gains.latency_periods = 0;
  o.gains.actuator_latency_s = 1.0e-3;
  LoopOptions frozen = o;
  frozen.gains.lag_adaptation_rate_per_s = 0.0;
  const LoopResult adapted = run_loop(o);
  const LoopResult fixed = run_loop(frozen);
  ASSERT_TRUE(adapted.ok && fixed.ok);
  RecordProperty("extra_lag_ms", std::to_string(adapted.final_extra_lag_s * 1e3));
  RecordProperty("adapted_rms_um", std::to_string(adapted.rms_error_m * 1e6));
  RecordProperty("fixed_rms_um", std::to_string(fixed.rms_error_m * 1e6));
  // Measured: 11.72 ms; 10.9 um RMS against 1901 um with the lag frozen (the default gains'
  // loop does not survive the 12 ms it does not know).
  const double expected = (2.0 * 1.0 / 100.0 + 2.0e-3) - (2.0 * 0.7 / 150.0 + 1.0e-3);
  EXPECT_NEAR(adapted.final_extra_lag_s, expected, 0.1 * expected);
  EXPECT_EQ(fixed.final_extra_lag_s, 0.0);
  EXPECT_LT(3.0 * adapted.rms_error_m, fixed.rms_error_m);
}

TEST(ArcLeso, TheOilColumnsComplianceFromTheMeasuredPressureTakesAForce) {
  // A 1000 N force from 1 s deflects the oil column by F / K_h (17 um at the centre) and
  // lowers the valve's flow by the load pressure: the law that reads both from the measured
  // pressures (compliance_gain 1, the flow gain at the filtered measured load pressure) keeps
  // the error under the force smaller than the one that sees only the position.
  LoopOptions o;
  o.disturbance.profile = sim::ConstantForce{1000.0};
  o.disturbance.on_s = 1.0;
  o.gains.compliance_gain = 1.0;  // off by default
  LoopOptions blind = o;
  blind.gains.compliance_gain = 0.0;
  blind.gains.pressure_rate_bandwidth_rad_per_s = 0.0;
  blind.gains.measured_pressure_weight = 0.0;
  const LoopResult reading = run_loop(o);
  const LoopResult position_only = run_loop(blind);
  ASSERT_TRUE(reading.ok && position_only.ok);
  RecordProperty("reading_rms_um", std::to_string(reading.rms_error_m * 1e6));
  RecordProperty("position_only_rms_um", std::to_string(position_only.rms_error_m * 1e6));
  // Measured: 1.95 against 3.28 um RMS; the peak at the step itself (34 um) is the same for
  // both (a force step is not seen before it acts).
  EXPECT_LT(reading.rms_error_m, 0.7 * position_only.rms_error_m);
}

TEST(ArcLeso, TheTransducersOffsetIsEstimatedAndKeptOutOfTheFlowGain) {
  // Offsets of +75 / -75 kPa bias the measured load pressure by 150 kPa. The flow gain at the
  // measured load pressure, sqrt(p_s - sgn(u) p_L), then errs by about +-0.5 % with the sign
  // of the opening: a velocity error that reverses with the motion, which theta (one factor
  // for both directions) cannot take. The offset estimate (the slow part of the measured minus
  // the design model's desired load pressure, 1 rad/s) finds the 150 kPa and removes it.
  LoopOptions o;
  o.pressure1_offset_Pa = 75.0e3;
  o.pressure2_offset_Pa = -75.0e3;
  o.gains.compliance_gain = 1.0;
  o.gains.pressure_offset_bandwidth_rad_per_s = 1.0;
  LoopOptions biased = o;
  biased.gains.pressure_offset_bandwidth_rad_per_s = 0.0;
  LoopOptions unbiased = biased;
  unbiased.pressure1_offset_Pa = unbiased.pressure2_offset_Pa = 0.0;
  const LoopResult estimating = run_loop(o);
  const LoopResult trusting = run_loop(biased);
  const LoopResult reference = run_loop(unbiased);
  ASSERT_TRUE(estimating.ok && trusting.ok && reference.ok);
  RecordProperty("estimating_rms_um", std::to_string(estimating.rms_error_m * 1e6));
  RecordProperty("trusting_rms_um", std::to_string(trusting.rms_error_m * 1e6));
  RecordProperty("unbiased_rms_um", std::to_string(reference.rms_error_m * 1e6));
  RecordProperty("offset_estimate_kPa", std::to_string(estimating.final_pressure_offset_Pa / 1e3));
  EXPECT_NEAR(estimating.final_pressure_offset_Pa, 150.0e3, 15.0e3);
  EXPECT_LT(estimating.rms_error_m, 0.8 * trusting.rms_error_m);
  EXPECT_LT(estimating.rms_error_m, 1.2 * reference.rms_error_m);
}

TEST(ArcLeso, TheSupplyPressureIsReadFromTheChamberPressures) {
  // A supply 10 % below the design's lowers the velocity gain by 5 %. With the gain
  // adaptation off, only the supply estimate p1 + p2 - 2 p_r (a matched, critically centred
  // valve splits the supply symmetrically) can restore it.
  LoopOptions o;
  o.plant.fluid.supply_pressure_Pa = 0.9 * o.design.fluid.supply_pressure_Pa;
  o.gains.adaptation_rate_per_s = 0.0;
  o.gains.supply_estimate_bandwidth_rad_per_s = 1.0;
  LoopOptions design_supply = o;
  design_supply.gains.supply_estimate_bandwidth_rad_per_s = 0.0;
  const LoopResult reading = run_loop(o);
  const LoopResult assuming = run_loop(design_supply);
  ASSERT_TRUE(reading.ok && assuming.ok);
  RecordProperty("reading_rms_um", std::to_string(reading.rms_error_m * 1e6));
  RecordProperty("assuming_rms_um", std::to_string(assuming.rms_error_m * 1e6));
  RecordProperty("supply_estimate_MPa", std::to_string(reading.final_supply_estimate_Pa / 1e6));
  EXPECT_NEAR(reading.final_supply_estimate_Pa, o.plant.fluid.supply_pressure_Pa,
              0.01 * o.plant.fluid.supply_pressure_Pa);
  EXPECT_LT(reading.rms_error_m, 0.7 * assuming.rms_error_m);
}

TEST(ArcLeso, TheCoulombFrictionIsFittedAndItsPressureStepAnticipated) {
  // 300 N of Coulomb friction (450 N breakaway) steps the load pressure by 2 F_c / A = 167 kPa
  // at each reversal; the oil column gives up c_p 167 kPa = 10 um there. The friction estimate
  // (fitted with the offset to the measured load pressure) puts the step into the desired load
  // pressure, whose rate the compliance feedforward anticipates through the spool lag.
  LoopOptions o;
  o.plant.load.coulomb_friction_N = 300.0;
  o.plant.load.static_friction_N = 450.0;
  o.gains.compliance_gain = 1.0;
  o.gains.pressure_offset_bandwidth_rad_per_s = 1.0;
  o.gains.friction_adaptation_bandwidth_rad_per_s = 3.0;
  o.gains.friction_smoothing_velocity_m_per_s = 0.002;
  o.gains.anticipated_pressure_rate_weight = 1.0;
  LoopOptions without = o;
  without.gains.friction_adaptation_bandwidth_rad_per_s = 0.0;
  without.gains.anticipated_pressure_rate_weight = 0.0;
  const LoopResult modelled = run_loop(o);
  const LoopResult unmodelled = run_loop(without);
  ASSERT_TRUE(modelled.ok && unmodelled.ok);
  RecordProperty("modelled_rms_um", std::to_string(modelled.rms_error_m * 1e6));
  RecordProperty("unmodelled_rms_um", std::to_string(unmodelled.rms_error_m * 1e6));
  RecordProperty("friction_estimate_N", std::to_string(modelled.final_friction_estimate_N));
  EXPECT_NEAR(modelled.final_friction_estimate_N, 300.0, 45.0);
  EXPECT_LT(modelled.rms_error_m, 0.8 * unmodelled.rms_error_m);
}

Measurement sample(double position_m) {
  Measurement m;
  m.position_m = position_m;
  m.pressure1_Pa = 7.5e6;
  m.pressure2_Pa = 7.5e6;
  return m;
}

ReferenceSample ramp(double t) { return {0.01 * t, 0.01, 0.0, 0.0}; }

/// The plant of the controller's own design model (static valve, no latency): y' = b u + d,
/// with b the velocity gain the controller reports for the command (signals()[5]).
struct ModelPlant {
  double position_m = -1.0e-4;
  double drift_m_per_s = 0.0;
  void advance(const ArcLeso& c, double u) {
    position_m += kPeriod * (c.signals()[5] * u + drift_m_per_s);
  }
};

/// Gains for the model plant above: a static valve and a fresh sample.
ArcLesoGains model_plant_gains() {
  ArcLesoGains g;
  g.spool_bandwidth_rad_per_s = 0.0;
  g.latency_periods = 0;
  g.adaptation_rate_per_s = 0.0;
  return g;
}

TEST(ArcLeso, ADroppedSampleHoldsTheCommandPredictsThroughAndIsCounted) {
  const ArcLesoGains g = model_plant_gains();
  ArcLeso c(g, model::PlantParameters{}, kPeriod);
  ModelPlant plant;
  plant.drift_m_per_s = 2.0e-3;
  double last = 0.0;
  const auto bad = [](int k) { return k == 100 || (k >= 150 && k < 153); };
  for (int k = 0; k < 200; ++k) {
    const double t = k * kPeriod;
    Measurement m = sample(plant.position_m);
    if (bad(k)) m.position_m = std::numeric_limits<double>::quiet_NaN();
    const Command u = c.update(m, ramp(t));
    if (bad(k)) {
      EXPECT_EQ(u.fault, Fault::kNonFiniteMeasurement);
      EXPECT_EQ(u.voltage_V, last) << "k = " << k;  // held, not 0 V
    } else {
      EXPECT_EQ(u.fault, Fault::kNone);
      last = u.voltage_V;
      if (k == 101 || k == 153) {
        // The observer predicted through the gap with the command that was applied, so it is
        // where the plant is: an observer that skipped the periods would be late by the 12 mm/s
        // travel of each missed period, 12 um per period.
        EXPECT_NEAR(c.signals()[1], plant.position_m, 0.5e-6) << "k = " << k;
      }
    }
    plant.advance(c, u.voltage_V);
  }
  EXPECT_EQ(c.dropped_samples(), 4);
  EXPECT_EQ(c.signals()[9], 4.0);
  c.reset();
  EXPECT_EQ(c.dropped_samples(), 0);
}

TEST(ArcLeso, ObserverFindsAConstantDisturbanceAtItsPlacedPole) {
  // An unknown constant velocity d on the model plant: the LESO's error obeys e_{k+1} =
  // F (I - l H) e_k with a double pole p = exp(-omega_o T): after n steps it is (a + b n) p^n,
  // with omega_o = 200 rad/s p^60 = exp(-12) = 6e-6. Slower poles leave more after 60 steps.
  for (const double bandwidth : {200.0, 40.0}) {
    ArcLesoGains g = model_plant_gains();
    g.observer_bandwidth_rad_per_s = bandwidth;
    ArcLeso c(g, model::PlantParameters{}, kPeriod);
    ModelPlant plant;
    plant.drift_m_per_s = 1.0e-3;
    for (int k = 0; k < 60; ++k) {
      const Command u = c.update(sample(plant.position_m), {0.0, 0.0, 0.0, 0.0});
      plant.advance(c, u.voltage_V);
    }
    const double error = std::abs(c.signals()[3] - 1.0e-3);
    if (bandwidth == 200.0) {
      EXPECT_LT(error, 2.0e-5);
    } else {
      EXPECT_GT(error, 1.0e-4);  // exp(-2.4) (1 + 2.4) = 0.3 of the initial error remains
    }
  }
}

/// The law with `g` on its own model (ModelPlant), the reference at rest and white position
/// noise of std `sigma_m` (seeded): the piston's RMS over 195 s, after 5 s in which the
/// observer's and the loop's start dies out.
double piston_rms_under_position_noise(const ArcLesoGains& g, double sigma_m, std::uint64_t seed) {
  ArcLeso c(g, model::PlantParameters{}, kPeriod);
  ModelPlant plant;
  plant.position_m = 0.0;
  std::mt19937_64 generator(seed);
  std::normal_distribution<double> noise(0.0, sigma_m);
  double sum_squares = 0.0;
  int samples = 0;
  for (int step = 0; step < 200000; ++step) {
    const Command u = c.update(sample(plant.position_m + noise(generator)), {0.0, 0.0, 0.0, 0.0});
    plant.advance(c, u.voltage_V);
    if (step >= 5000) {
      sum_squares += plant.position_m * plant.position_m;
      ++samples;
    }
  }
  return std::sqrt(sum_squares / samples);
}

TEST(ArcLeso, ThePositionNoiseReachesThePistonAsEquationR9Says) {
  // R9 (docs/controllers.md, "Where the median is lost"): with the model exact, the tracking
  // error is H(s) n, H = [(k_p l1 + l2) s + k_p l2] / ((s + k_p)(s^2 + l1 s + l2)),
  // l1 = 2 omega_o, l2 = omega_o^2 (about 1 between k_p and omega_o). For white noise of std
  // sigma sampled every T its variance is sigma^2 (T / pi) int_0^{pi / T} |H(j w)|^2 dw.
  constexpr double kSigma = 45.0e-6;  // U's median position noise
  struct Case {
    double position_gain_per_s, observer_bandwidth_rad_per_s;
  };
  for (const Case k : {Case{7.0, 30.0}, Case{40.0, 5.0}}) {
    const double l1 = 2.0 * k.observer_bandwidth_rad_per_s;
    const double l2 = k.observer_bandwidth_rad_per_s * k.observer_bandwidth_rad_per_s;
    const double kp = k.position_gain_per_s;
    constexpr int kPoints = 200000;
    const double dw = std::numbers::pi / kPeriod / kPoints;
    double integral = 0.0;
    for (int i = 0; i < kPoints; ++i) {
      const std::complex<double> s(0.0, (i + 0.5) * dw);
      const std::complex<double> h =
          ((kp * l1 + l2) * s + kp * l2) / ((s + kp) * (s * s + l1 * s + l2));
      integral += std::norm(h) * dw;
    }
    const double predicted_rms_m = kSigma * std::sqrt(kPeriod / std::numbers::pi * integral);

    ArcLesoGains g = model_plant_gains();
    g.position_gain_per_s = kp;
    g.observer_bandwidth_rad_per_s = k.observer_bandwidth_rad_per_s;
    const double measured_rms_m = piston_rms_under_position_noise(g, kSigma, 7);
    RecordProperty("predicted_rms_um_" + std::to_string(static_cast<int>(kp)),
                   std::to_string(predicted_rms_m * 1e6));
    RecordProperty("measured_rms_um_" + std::to_string(static_cast<int>(kp)),
                   std::to_string(measured_rms_m * 1e6));
    // Measured: 5.25 against 5.17 um (7 /s, 30 rad/s), 3.42 against 3.40 um (40 /s, 5 rad/s).
    EXPECT_NEAR(measured_rms_m, predicted_rms_m, 0.1 * predicted_rms_m)
        << "k_p " << kp << " /s, omega_o " << k.observer_bandwidth_rad_per_s << " rad/s";
  }
}

TEST(ArcLeso, TheKalmanFloorOfTheMedianSectionIsTheFiltersSteadyVariance) {
  // docs/controllers.md, "Where the median is lost", "A floor for any law on this sensor": a
  // Kalman filter for the position with the disturbance velocity d a random walk of intensity
  // q ((m/s)^2/s) and white position noise of std sigma sampled every T has the steady
  // position-error variance P = sqrt(2) q^(1/4) r^(3/4), r = sigma^2 T. Checked against the
  // sampled filter's own Riccati recursion (x+ = x + T d, d+ = d + w, var w = q T; y = x + n),
  // at U's median noise and the q the section quotes (3.6-3.8 um with the force, 3.1 without).
  constexpr double kSigma = 45.0e-6;
  struct Case {
    double q, floor_m;
  };
  for (const Case k : {Case{0.913e-9, 3.63e-6}, Case{1.31e-9, 3.80e-6}, Case{0.26e-9, 3.10e-6}}) {
    double p11 = 1.0e-6, p12 = 0.0, p22 = 1.0e-6;  // posterior covariance of (x, d)
    for (int step = 0; step < 200000; ++step) {
      const double m11 = p11 + 2.0 * kPeriod * p12 + kPeriod * kPeriod * p22;
      const double m12 = p12 + kPeriod * p22;
      const double m22 = p22 + k.q * kPeriod;
      const double gain_x = m11 / (m11 + kSigma * kSigma);
      const double gain_d = m12 / (m11 + kSigma * kSigma);
      p11 = (1.0 - gain_x) * m11;
      p12 = (1.0 - gain_x) * m12;
      p22 = m22 - gain_d * m12;
    }
    const double formula =
        std::sqrt(std::sqrt(2.0) * std::pow(k.q, 0.25) * std::pow(kSigma * kSigma * kPeriod, 0.75));
    EXPECT_NEAR(std::sqrt(p11), formula, 0.01 * formula) << "q " << k.q;
    EXPECT_NEAR(formula, k.floor_m, 0.01e-6) << "q " << k.q;
  }
}

/// The recurrence e_{k+2} = sum e_{k+1} - product e_k fitted to the law's own disturbance-
/// estimate error e = d0 - d^ over its first 6 periods on the exact model with a constant
/// velocity disturbance d0 = 1 mm/s, and how far the 6th error is from what the fit predicts.
constexpr double kRecurrenceDrift_m_per_s = 1.0e-3;
struct ObserverRecurrence {
  double pole_sum = 0.0, pole_product = 0.0, next_error_residual_m_per_s = 0.0;
};
ObserverRecurrence fitted_observer_recurrence(const ArcLesoGains& g) {
  ArcLeso c(g, model::PlantParameters{}, kPeriod);
  ModelPlant plant;
  plant.drift_m_per_s = kRecurrenceDrift_m_per_s;
  std::vector<double> error;
  for (int step = 0; step < 6; ++step) {
    const Command u = c.update(sample(plant.position_m), {0.0, 0.0, 0.0, 0.0});
    error.push_back(plant.drift_m_per_s - c.signals()[3]);
    plant.advance(c, u.voltage_V);
  }
  // From steps 1-4 (step 0 is the start: y^ = the sample).
  const double det = error[2] * error[2] - error[1] * error[3];
  ObserverRecurrence fit;
  fit.pole_sum = (error[3] * error[2] - error[1] * error[4]) / det;
  fit.pole_product = (error[3] * error[3] - error[2] * error[4]) / det;
  fit.next_error_residual_m_per_s =
      error[5] - (fit.pole_sum * error[4] - fit.pole_product * error[3]);
  return fit;
}

TEST(ArcLeso, TheObserversPolesSitWhereThePoleRatioPutsThem) {
  // R10 (docs/controllers.md, "Made robust", part 9): on an exact model with a constant
  // velocity disturbance d0 the observer's error (y - y^-, d0 - d^-) evolves on its own, by
  // [[1 - l1 - T l2, T], [-l2, 1]], whose characteristic polynomial is z^2 - (p1 + p2) z + p1 p2
  // with p1, p2 = exp(-omega_o rho T), exp(-omega_o T / rho). The posterior errors d0 - d^ obey
  // the same recurrence; fitting it to the law's own estimates gives back both poles.
  struct Case {
    double observer_bandwidth_rad_per_s, pole_ratio;
  };
  for (const Case k : {Case{43.0, 1.0}, Case{300.0, 20.0}, Case{100.0, 4.0}}) {
    ArcLesoGains g = model_plant_gains();
    g.observer_bandwidth_rad_per_s = k.observer_bandwidth_rad_per_s;
    g.observer_pole_ratio = k.pole_ratio;
    const ObserverRecurrence fit = fitted_observer_recurrence(g);
    const double omega_T = k.observer_bandwidth_rad_per_s * kPeriod;
    const double fast = std::exp(-omega_T * k.pole_ratio);
    const double slow = std::exp(-omega_T / k.pole_ratio);
    EXPECT_NEAR(fit.pole_sum, fast + slow, 1.0e-6) << "rho " << k.pole_ratio;
    EXPECT_NEAR(fit.pole_product, fast * slow, 1.0e-6) << "rho " << k.pole_ratio;
    // The next error follows from the fitted recurrence: the fit is not a tautology.
    EXPECT_NEAR(fit.next_error_residual_m_per_s, 0.0, 1.0e-9 * kRecurrenceDrift_m_per_s);
  }
}

TEST(ArcLeso, SplitPolesPassTheNoiseTheDiscreteLoopPredicts) {
  // R10: the law on its own model, x = (y, y^-, d^-) driven by the position noise n, is
  // x+ = A x + B n with nu = y + n - y^-, y^ = y^- + l1 nu, d^ = d^- + l2 nu,
  // b u = -k_p y^ - d^, y+ = y + T b u, y^-+ = y^ + T (b u + d^), d^-+ = d^. Its noise gain
  // sqrt(sum_k (C A^k B)^2) predicts the piston's RMS for white noise. Continuous R9 cannot:
  // the fast pole (omega_o rho = 6000 rad/s) lies beyond the Nyquist frequency.
  constexpr double kSigma = 45.0e-6;
  struct Case {
    double position_gain_per_s, observer_bandwidth_rad_per_s, pole_ratio;
  };
  double split_rms_m = 0.0;
  double double_root_rms_m = 0.0;
  // The U tunings of the two observers (docs/experiments.md, "Measured over U").
  for (const Case k : {Case{7.0, 300.0, 20.0}, Case{5.4, 43.4, 1.0}}) {
    const double omega_T = k.observer_bandwidth_rad_per_s * kPeriod;
    const double p1 = std::exp(-omega_T * k.pole_ratio);
    const double p2 = std::exp(-omega_T / k.pole_ratio);
    const double l1 = 1.0 - p1 * p2;
    const double l2 = (1.0 - p1) * (1.0 - p2) / kPeriod;
    const double kp = k.position_gain_per_s;
    // Rows: y^ = [l1, 1 - l1, 0] x + l1 n; d^ = [l2, -l2, 1] x + l2 n; b u = -k_p y^ - d^.
    const std::array<double, 3> yh{l1, 1.0 - l1, 0.0};
    const std::array<double, 3> dh{l2, -l2, 1.0};
    std::array<std::array<double, 3>, 3> a{};
    std::array<double, 3> b{};
    for (int j = 0; j < 3; ++j) {
      const double bu = -kp * yh[j] - dh[j];
      a[0][j] = (j == 0 ? 1.0 : 0.0) + kPeriod * bu;
      a[1][j] = yh[j] + kPeriod * (bu + dh[j]);
      a[2][j] = dh[j];
    }
    const double bu_n = -kp * l1 - l2;
    b = {kPeriod * bu_n, l1 + kPeriod * (bu_n + l2), l2};
    double sum_squares_gain = 0.0;
    std::array<double, 3> x = b;
    for (int step = 0; step < 100000; ++step) {
      sum_squares_gain += x[0] * x[0];
      std::array<double, 3> next{};
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) next[i] += a[i][j] * x[j];
      }
      x = next;
    }
    const double predicted_rms_m = kSigma * std::sqrt(sum_squares_gain);

    ArcLesoGains g = model_plant_gains();
    g.position_gain_per_s = kp;
    g.observer_bandwidth_rad_per_s = k.observer_bandwidth_rad_per_s;
    g.observer_pole_ratio = k.pole_ratio;
    const double measured_rms_m = piston_rms_under_position_noise(g, kSigma, 11);
    const std::string tag = k.pole_ratio > 1.0 ? "split" : "double_root";
    RecordProperty("predicted_rms_um_" + tag, std::to_string(predicted_rms_m * 1e6));
    RecordProperty("measured_rms_um_" + tag, std::to_string(measured_rms_m * 1e6));
    EXPECT_NEAR(measured_rms_m, predicted_rms_m, 0.05 * predicted_rms_m) << tag;
    (k.pole_ratio > 1.0 ? split_rms_m : double_root_rms_m) = measured_rms_m;
  }
  // At the gains each observer's U tuning picks, the split one passes less of the noise.
  EXPECT_LT(split_rms_m, double_root_rms_m);
}

TEST(ArcLeso, AcquisitionStartsWideAndEndsAsTheNarrowLoop) {
  // Part 10 of "Made robust" (docs/controllers.md): with acquisition ratio a the loop starts
  // with a k_p, a omega_o (and a times the adaptation rates) and narrows to k_p, omega_o over
  // tau_a. Three claims, each on the law's own model.
  ArcLesoGains narrow = model_plant_gains();
  narrow.position_gain_per_s = 3.0;
  narrow.observer_bandwidth_rad_per_s = 200.0;
  narrow.observer_pole_ratio = 20.0;
  ArcLesoGains acquiring = narrow;
  acquiring.acquisition_gain_ratio = 3.0;
  acquiring.acquisition_time_s = 2.0;
  ArcLesoGains wide = narrow;
  wide.position_gain_per_s = 9.0;
  wide.observer_bandwidth_rad_per_s = 600.0;

  // 1. At the start the observer's poles are those of 3 omega_o: the recurrence of the
  // disturbance-estimate error (as in TheObserversPolesSitWhereThePoleRatioPutsThem) over the
  // first 6 ms, when the smoothstep has moved the factor by less than 1e-5.
  {
    // Poles that a 6-step fit resolves (omega_o 100 rad/s, rho 4: 0.30 and 0.93 at 3 omega_o).
    ArcLesoGains resolved = acquiring;
    resolved.observer_bandwidth_rad_per_s = 100.0;
    resolved.observer_pole_ratio = 4.0;
    const ObserverRecurrence fit = fitted_observer_recurrence(resolved);
    const double omega_T = 3.0 * resolved.observer_bandwidth_rad_per_s * kPeriod;
    EXPECT_NEAR(fit.pole_sum, std::exp(-omega_T * 4.0) + std::exp(-omega_T / 4.0), 1.0e-5);
    EXPECT_NEAR(fit.pole_product, std::exp(-omega_T * 4.0) * std::exp(-omega_T / 4.0), 1.0e-5);
    // omega_o itself would give 0.67 + 0.975 = 1.645 and 0.65.
    EXPECT_GT(std::abs(fit.pole_sum - (std::exp(-0.4) + std::exp(-0.025))), 0.1);
  }

  // 1b. At the start the acquiring law is the wide law with the adaptation rates a times
  // too: theta^ and delta^ move as the wide law's over the first 20 ms (the smoothstep's
  // factor within 1e-4 of a), three times faster than the narrow law's would.
  {
    ArcLesoGains adapting_narrow = narrow;
    adapting_narrow.adaptation_rate_per_s = 5.0;
    adapting_narrow.lag_adaptation_rate_per_s = 10.0;
    ArcLesoGains adapting_acquiring = adapting_narrow;
    adapting_acquiring.acquisition_gain_ratio = 3.0;
    adapting_acquiring.acquisition_time_s = 2.0;
    ArcLesoGains adapting_wide = wide;
    adapting_wide.adaptation_rate_per_s = 15.0;
    adapting_wide.lag_adaptation_rate_per_s = 30.0;
    const auto estimates_after = [](const ArcLesoGains& g) {
      ArcLeso c(g, model::PlantParameters{}, kPeriod);
      ModelPlant plant;
      plant.drift_m_per_s = 2.0e-3;
      for (int step = 0; step < 20; ++step) {
        const double t = step * kPeriod;
        constexpr double kAcceleration = 0.5;  // m/s^2: w and w' both nonzero
        const Command u =
            c.update(sample(plant.position_m),
                     {0.5 * kAcceleration * t * t, kAcceleration * t, kAcceleration, 0.0});
        plant.advance(c, u.voltage_V);
      }
      return std::pair{c.signals()[4] - 1.0, c.signals()[10]};
    };
    const auto [theta_wide, delta_wide] = estimates_after(adapting_wide);
    const auto [theta_acquiring, delta_acquiring] = estimates_after(adapting_acquiring);
    const auto [theta_narrow, delta_narrow] = estimates_after(adapting_narrow);
    ASSERT_GT(std::abs(theta_wide), 1.0e-7);
    ASSERT_GT(std::abs(delta_wide), 1.0e-9);
    EXPECT_NEAR(theta_acquiring, theta_wide, 1.0e-3 * std::abs(theta_wide));
    EXPECT_NEAR(delta_acquiring, delta_wide, 1.0e-3 * std::abs(delta_wide));
    EXPECT_GT(std::abs(theta_wide - theta_narrow), 0.3 * std::abs(theta_wide));
  }

  // 2. It pulls in a start error as the wide loop does and, after tau_a, is the narrow loop:
  // the same noise sequence gives the same piston (the difference decays on the narrow loop's
  // own dynamics), which passes less noise than the wide one.
  constexpr double kSigma = 45.0e-6;
  constexpr int kSteps = 7000;
  struct Run {
    double error_at_half_s_m = 0.0;
    std::vector<double> piston_m;
  };
  const auto run = [&](const ArcLesoGains& g, double sigma_m) {
    ArcLeso c(g, model::PlantParameters{}, kPeriod);
    ModelPlant plant;
    plant.position_m = -1.0e-3;  // a 1 mm start error
    plant.drift_m_per_s = 2.0e-3;
    std::mt19937_64 generator(5);
    std::normal_distribution<double> noise(0.0, 1.0);
    Run out;
    for (int step = 0; step < kSteps; ++step) {
      const Command u =
          c.update(sample(plant.position_m + sigma_m * noise(generator)), {0.0, 0.0, 0.0, 0.0});
      plant.advance(c, u.voltage_V);
      if (step == 499) out.error_at_half_s_m = std::abs(plant.position_m);
      out.piston_m.push_back(plant.position_m);
    }
    return out;
  };
  const Run clean_narrow = run(narrow, 0.0);
  const Run clean_acquiring = run(acquiring, 0.0);
  const Run clean_wide = run(wide, 0.0);
  RecordProperty("start_error_at_0_5_s_um_narrow",
                 std::to_string(clean_narrow.error_at_half_s_m * 1e6));
  RecordProperty("start_error_at_0_5_s_um_acquiring",
                 std::to_string(clean_acquiring.error_at_half_s_m * 1e6));
  RecordProperty("start_error_at_0_5_s_um_wide",
                 std::to_string(clean_wide.error_at_half_s_m * 1e6));
  EXPECT_LT(clean_acquiring.error_at_half_s_m, 0.2 * clean_narrow.error_at_half_s_m);

  const Run noisy_narrow = run(narrow, kSigma);
  const Run noisy_acquiring = run(acquiring, kSigma);
  const Run noisy_wide = run(wide, kSigma);
  const auto rms_after = [](const std::vector<double>& x, int from) {
    double sum = 0.0;
    for (std::size_t k = from; k < x.size(); ++k) sum += x[k] * x[k];
    return std::sqrt(sum / static_cast<double>(x.size() - from));
  };
  const auto rms_difference_after = [](const std::vector<double>& x, const std::vector<double>& y,
                                       int from) {
    double sum = 0.0;
    for (std::size_t k = from; k < x.size(); ++k) sum += (x[k] - y[k]) * (x[k] - y[k]);
    return std::sqrt(sum / static_cast<double>(x.size() - from));
  };
  constexpr int kAfterAcquisition = 4000;  // tau_a + 2 s
  const double narrow_rms_m = rms_after(noisy_narrow.piston_m, kAfterAcquisition);
  const double wide_rms_m = rms_after(noisy_wide.piston_m, kAfterAcquisition);
  RecordProperty("noise_rms_um_narrow", std::to_string(narrow_rms_m * 1e6));
  RecordProperty("noise_rms_um_wide", std::to_string(wide_rms_m * 1e6));
  EXPECT_LT(
      rms_difference_after(noisy_acquiring.piston_m, noisy_narrow.piston_m, kAfterAcquisition),
      1.0e-3 * narrow_rms_m);
  EXPECT_LT(narrow_rms_m, 0.75 * wide_rms_m);
}

TEST(ArcLeso, InvalidGainsAreRefusedWithTheirRule) {
  ArcLesoGains g;
  g.max_gain_ratio = 1.0;
  EXPECT_FALSE(validate(g).empty());
  EXPECT_THROW(ArcLeso(g, model::PlantParameters{}, kPeriod), std::invalid_argument);
  ArcLesoGains late;
  late.latency_periods = ArcLesoGains::kMaxLatencyPeriods + 1;
  EXPECT_THROW(ArcLeso(late, model::PlantParameters{}, kPeriod), std::invalid_argument);
  ArcLeso ok(ArcLesoGains{}, model::PlantParameters{}, kPeriod);
  ArcLesoGains other_latency;
  other_latency.latency_periods = 2;
  ArcLesoGains other_spool;
  other_spool.spool_bandwidth_rad_per_s = 100.0;
  EXPECT_FALSE(ok.set_gains(other_spool));
  EXPECT_FALSE(ok.set_gains(other_latency));
  // The observer's poles are structure too: a step of l2 under noise leaves (l2 - l2') times the
  // latest noise sample in d^ (docs/controllers.md, "Tried and dropped at the ninth stop").
  ArcLesoGains other_observer;
  other_observer.observer_bandwidth_rad_per_s = 0.5 * ArcLesoGains{}.observer_bandwidth_rad_per_s;
  ArcLesoGains other_pole_ratio;
  other_pole_ratio.observer_pole_ratio = 20.0;
  EXPECT_FALSE(ok.set_gains(other_observer));
  EXPECT_FALSE(ok.set_gains(other_pole_ratio));
  ArcLesoGains stiffer;
  stiffer.position_gain_per_s = 80.0;
  EXPECT_TRUE(ok.set_gains(stiffer));
}

TEST(ArcLeso, StateRoundTrips) {
  ArcLesoGains g;
  g.latency_periods = 2;
  ArcLeso a(g, model::PlantParameters{}, kPeriod);
  for (int k = 0; k < 30; ++k) (void)a.update(sample(0.001 * k), ramp(k * kPeriod));
  ArcLeso b(g, model::PlantParameters{}, kPeriod);
  b.set_state(a.state());
  const Command ca = a.update(sample(0.03), ramp(0.03));
  const Command cb = b.update(sample(0.03), ramp(0.03));
  EXPECT_EQ(ca.voltage_V, cb.voltage_V);
}

TEST(ArcLeso, TheOffsetEstimateStartsFromTheLoadAtRest) {
  // The first sample primes the offset with the measured load pressure less k_s y / A (0 for
  // the paper's plant): the loop starts at rest, where a moving reference's p_Ld is not yet
  // the load pressure.
  ArcLesoGains g = model_plant_gains();
  g.pressure_offset_bandwidth_rad_per_s = 1.0;
  ArcLeso c(g, model::PlantParameters{}, kPeriod);
  Measurement m = sample(0.0);
  m.pressure1_Pa = 7.5e6 + 40.0e3;
  m.pressure2_Pa = 7.5e6 - 40.0e3;
  (void)c.update(m, ramp(0.0));
  EXPECT_DOUBLE_EQ(c.signals()[11], 80.0e3);
}

}  // namespace
}  // namespace hydrosteer::control
