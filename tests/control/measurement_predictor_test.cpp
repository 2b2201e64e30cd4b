// The shared measurement predictor (control/measurement_predictor.hpp) and the command path it
// stands on (control/command_path.hpp): the reference preview is the Taylor series, the
// prediction carries a position across the latency as the model plant moves, off it changes
// nothing, and on a late rig it lets PID+FF track where it could not.

#include <gtest/gtest.h>

#include <cmath>

#include "closed_loop_support.hpp"
#include "hydrosteer/control/any_controller.hpp"
#include "hydrosteer/control/measurement_predictor.hpp"

namespace hydrosteer::control {
namespace {

constexpr double kPredictorPeriod_s = 1.0e-3;

ReferenceSample sine(double t, double amplitude = 0.02, double w = 2.0 * M_PI) {
  return {amplitude * std::sin(w * t), amplitude * w * std::cos(w * t),
          -amplitude * w * w * std::sin(w * t), -amplitude * w * w * w * std::cos(w * t)};
}

TEST(CommandPath, PreviewIsTheTaylorSeriesToTheJerk) {
  // r(t + D) - preview(r(t), D) is the series' remainder: at most A w^4 D^4 / 24 for the
  // position, A w^4 D^3 / 6 for the velocity, A w^4 D^2 / 2 for the acceleration.
  const double a = 0.02, w = 2.0 * M_PI, d = 2.0e-3;
  for (double t = 0.0; t < 1.0; t += 0.01) {
    const ReferenceSample p = preview(sine(t), d);
    const ReferenceSample exact = sine(t + d);
    const double w4 = a * std::pow(w, 4);
    EXPECT_LE(std::abs(p.position_m - exact.position_m), w4 * std::pow(d, 4) / 24.0 + 1e-18);
    EXPECT_LE(std::abs(p.velocity_m_per_s - exact.velocity_m_per_s),
              w4 * std::pow(d, 3) / 6.0 + 1e-18);
    EXPECT_LE(std::abs(p.acceleration_m_per_s2 - exact.acceleration_m_per_s2),
              w4 * d * d / 2.0 + 1e-15);
  }
  EXPECT_EQ(preview(sine(0.3), 0.0).position_m, sine(0.3).position_m);
}

TEST(CommandPath, TheHorizonCountsBothSidesOfTheLatency) {
  // Sample age 2 and an actuator latency of 1.4 periods: from the sample's instant the command
  // of t_k acts 3 whole periods and 0.4 of one later.
  const CommandPath path({150.0, 0.7, 2, 1.4e-3}, kPredictorPeriod_s);
  EXPECT_EQ(path.whole_periods(), 3);
  EXPECT_NEAR(path.head_s(), 0.4e-3, 1e-15);
  EXPECT_EQ(path.preview_s(), 1.4e-3);
  EXPECT_THROW(CommandPath({150.0, 0.7, 4, 4.0e-3}, kPredictorPeriod_s),
               std::invalid_argument);  // 8 > 7
  EXPECT_THROW(CommandPath({150.0, 0.7, 0, -1.0e-3}, kPredictorPeriod_s), std::invalid_argument);
}

TEST(CommandPath, APeriodSplitAtTheSwitchIsTheExactSpoolResponse) {
  // The period with a switch at 0.3 T equals the spool integrated in two fine steps: the
  // segments' matrix exponentials against a 10 000-step RK4 of the same spool.
  const CommandPath path({150.0, 0.7, 0, 0.3e-3}, kPredictorPeriod_s);
  const CommandPath::Spool x0{0.4, 30.0};
  const CommandPath::Motion m = path.period(x0, 1.0, -2.0);
  double x = x0.position_V, v = x0.rate_V_per_s, q = 0.0;
  const int n = 10000;
  const double h = kPredictorPeriod_s / n, w = 150.0, z = 0.7;
  const auto f = [&](double xx, double vv, double u) { return w * w * (u - xx) - 2 * z * w * vv; };
  for (int i = 0; i < n; ++i) {
    const double u = (i + 0.5) * h < 0.3e-3 ? 1.0 : -2.0;
    // RK4 on (q, x, v)
    const double k1q = x, k1x = v, k1v = f(x, v, u);
    const double k2q = x + 0.5 * h * k1x, k2x = v + 0.5 * h * k1v,
                 k2v = f(x + 0.5 * h * k1x, v + 0.5 * h * k1v, u);
    const double k3q = x + 0.5 * h * k2x, k3x = v + 0.5 * h * k2v,
                 k3v = f(x + 0.5 * h * k2x, v + 0.5 * h * k2v, u);
    const double k4q = x + h * k3x, k4x = v + h * k3v, k4v = f(x + h * k3x, v + h * k3v, u);
    q += h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  EXPECT_NEAR(m.end.position_V, x, 1e-9);
  EXPECT_NEAR(m.end.rate_V_per_s, v, 1e-6);
  EXPECT_NEAR(m.integral_V_s, q, 1e-12);
  EXPECT_NEAR(m.change_V, x - x0.position_V, 1e-9);
}

TEST(MeasurementPredictor, OffItChangesNothing) {
  const PidGains plain;
  PidGains zero_horizon = plain;
  zero_horizon.predictor_spool_bandwidth_rad_per_s = 150.0;  // a model, but no horizon: off
  AnyController a = make_controller(plain, model::PlantParameters{}, kPredictorPeriod_s);
  AnyController b = make_controller(zero_horizon, model::PlantParameters{}, kPredictorPeriod_s);
  for (int k = 0; k < 2000; ++k) {
    Measurement m;
    m.position_m = 0.01 * std::sin(3.0 * k * kPredictorPeriod_s);
    m.pressure1_Pa = 7.6e6;
    m.pressure2_Pa = 7.4e6;
    const ReferenceSample r = sine(k * kPredictorPeriod_s);
    const double ua = std::visit([&](auto& c) { return c.update(m, r).voltage_V; }, a);
    const double ub = std::visit([&](auto& c) { return c.update(m, r).voltage_V; }, b);
    ASSERT_EQ(ua, ub) << k;
  }
}

TEST(MeasurementPredictor, CarriesThePositionAcrossTheLatencyAsTheModelPlantMoves) {
  // A model-exact plant: y' = b x_v with the predictor's own spool and constant b (zero
  // load pressure), the sample 2 periods old and the valve 1.5 periods late. The prediction
  // must be the plant's position at t_k + D_a.
  const model::PlantParameters nominal;
  PredictorSettings s{2, 1.5e-3, 150.0, kPredictorSpoolDamping};
  MeasurementPredictor predictor(s, nominal, kPredictorPeriod_s);
  const FlowSource flow(nominal, 0.05);
  const double b = flow.nominal_gain();
  // The truth: the same command path integrated finely, commands u_k = sin(5 t_k) V.
  const CommandPath truth_path({150.0, kPredictorSpoolDamping, 0, 1.5e-3}, kPredictorPeriod_s);
  CommandPath::Spool spool{};
  double y = 0.0;
  std::vector<double> positions{0.0};  // y(t_j) of the truth
  std::vector<double> commands;
  double worst = 0.0;
  for (int k = 0; k < 400; ++k) {
    const double u = std::sin(5.0 * k * kPredictorPeriod_s) * 2.0;
    // The truth over [t_k, t_k+1]: the valve holds u_{k-2} until the switch, then u_{k-1}.
    const double before = k >= 2 ? commands[static_cast<std::size_t>(k - 2)] : 0.0;
    const double after = k >= 1 ? commands[static_cast<std::size_t>(k - 1)] : 0.0;
    // The controller at t_k sees y(t_{k-2}) and predicts y(t_k + 1.5 T).
    if (k >= 4) {
      Measurement m;
      m.position_m = positions[static_cast<std::size_t>(k - 2)];
      ReferenceSample r{};
      predictor.predict(m, r);
      // y(t_k + 1.5 T) of the truth: continue the truth from t_k with the known commands.
      CommandPath::Spool sp = spool;
      double yy = y;
      const CommandPath::Motion p1 = truth_path.period(sp, before, after);
      yy += b * p1.integral_V_s;
      sp = p1.end;
      const CommandPath::Motion p2 = truth_path.head(sp, after);  // the head of [t_k+1, ..]
      yy += b * p2.integral_V_s;
      worst = std::max(worst, std::abs(m.position_m - yy));
    } else {
      Measurement m;
      m.position_m = positions[static_cast<std::size_t>(std::max(0, k - 2))];
      ReferenceSample r{};
      predictor.predict(m, r);
    }
    predictor.record(u, ReferenceSample{});
    commands.push_back(u);
    const CommandPath::Motion step = truth_path.period(spool, before, after);
    y += b * step.integral_V_s;
    spool = step.end;
    positions.push_back(y);
  }
  RecordProperty("worst_prediction_error_m", std::to_string(worst));
  EXPECT_LT(worst, 1.0e-12);
}

TEST(MeasurementPredictor, LetsPidTrackOnALateRig) {
  // The realistic spool and a loop 1 period late at the sensor and 1.5 periods at the valve:
  // PID+FF with the predictor that knows both tracks several times better than without.
  const auto run = [](bool predict) {
    sim::SimulationSettings settings;
    settings.duration_s = 4.0;
    sim::SensorParameters sensors;
    for (sim::ChannelParameters* c : {&sensors.position, &sensors.pressure1, &sensors.pressure2}) {
      c->noise_std = 0.0;
      c->adc_bits = 0;
      c->delay_samples = 1;
    }
    sim::ActuatorParameters actuator;
    actuator.delay_s = 1.5e-3;
    model::PlantParameters plant;
    plant.valve.dynamics = model::ValveDynamics::kSecondOrder;
    sim::Simulator simulator(model::Plant(plant), sim::SineReference{0.02, 1.0, 0.0, 0.0},
                             sim::Disturbance{}, sensors, actuator, settings);
    PidGains g;
    g.velocity_feedforward_V_s_per_m =
        1.0 / FlowSource(model::PlantParameters{}, 0.05).nominal_gain();
    if (predict) {
      g.predictor_sample_age_periods = 1;
      g.predictor_latency_s = 1.5e-3;
      g.predictor_spool_bandwidth_rad_per_s = 150.0;
    }
    AnyController controller = make_controller(g, model::PlantParameters{}, kPredictorPeriod_s);
    testing::TrackingRecorder recorder;
    const sim::RunResult result = sim::run_closed_loop(simulator, controller, recorder);
    EXPECT_TRUE(result.ok());
    return recorder.finish().rms_error_m;
  };
  const double with = run(true);
  const double without = run(false);
  RecordProperty("with_rms_um", std::to_string(with * 1e6));
  RecordProperty("without_rms_um", std::to_string(without * 1e6));
  EXPECT_LT(3.0 * with, without);
}

TEST(MeasurementPredictor, ALawRefusesToChangeItsPredictorOnline) {
  PidGains g;
  g.predictor_latency_s = 1.0e-3;
  Pid pid(g, model::PlantParameters{}, kPredictorPeriod_s);
  PidGains other = g;
  other.predictor_latency_s = 2.0e-3;
  EXPECT_FALSE(pid.set_gains(other));
  other = g;
  other.proportional_V_per_m *= 2.0;
  EXPECT_TRUE(pid.set_gains(other));
  // Without the nominal plant the predictor cannot be built.
  EXPECT_THROW(Pid(g, kPredictorPeriod_s), std::invalid_argument);
  // A horizon beyond the history is refused with the key.
  PidGains far = g;
  far.predictor_sample_age_periods = 6;
  far.predictor_latency_s = 3.0e-3;
  const auto errors = validate(ControllerConfig{far}, kPredictorPeriod_s);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().key, "predictor_latency_s");
}

}  // namespace
}  // namespace hydrosteer::control
