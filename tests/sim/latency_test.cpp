/// Sub-period (fractional) latency of the sensors and the actuator (docs/model.md, "Sensor and
/// actuator latency"). The reference for every claim is the same plant simulated at half (or a
/// tenth of) the control period, where the same delay is a whole number of periods and takes
/// the integer delay lines, whose behaviour is the one delay_samples always had.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <vector>

#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/cvode/cvode_integrator.hpp"
#include "hydrosteer/model/plant.hpp"
#include "hydrosteer/sim/scenario.hpp"
#include "hydrosteer/sim/simulator.hpp"
#include "support/allocation_counter.hpp"

namespace hydrosteer::sim {
namespace {

constexpr double kPeriod_s = 1.0e-3;

TEST(SplitDelay, WholePeriodsAndTheFraction) {
  const DelaySplit a = split_delay(0, 1.5e-3, kPeriod_s);
  EXPECT_EQ(a.whole_periods, 1);
  EXPECT_DOUBLE_EQ(a.fraction, 0.5);
  const DelaySplit b = split_delay(2, 0.25e-3, kPeriod_s);  // the two add
  EXPECT_EQ(b.whole_periods, 2);
  EXPECT_DOUBLE_EQ(b.fraction, 0.25);
  // 3e-3 / 1e-3 = 2.9999999999999996: a whole number of periods up to rounding is whole.
  const DelaySplit c = split_delay(0, 3.0e-3, kPeriod_s);
  EXPECT_EQ(c.whole_periods, 3);
  EXPECT_EQ(c.fraction, 0.0);
  const DelaySplit d = split_delay(4, 0.0, kPeriod_s);
  EXPECT_EQ(d.whole_periods, 4);
  EXPECT_EQ(d.fraction, 0.0);
  EXPECT_THROW((void)split_delay(0, -1.0e-4, kPeriod_s), std::invalid_argument);
  EXPECT_THROW((void)split_delay(0, std::nan(""), kPeriod_s), std::invalid_argument);
  EXPECT_THROW((void)split_delay(9999, 2.0e-3, kPeriod_s), std::invalid_argument);
  EXPECT_NO_THROW((void)split_delay(9999, 1.0e-3, kPeriod_s));
}

TEST(ActuatorDelayLine, HoldsTheDelayedCommandsAndSwitchesInsideThePeriod) {
  const auto held_sequence = [](double delay_s) {
    ActuatorParameters a;
    a.delay_s = delay_s;
    ActuatorDelayLine line(a, kPeriod_s);
    std::vector<ActuatorDelayLine::Held> out;
    for (int k = 0; k < 6; ++k) out.push_back(line.push(10.0 + k));  // u_k = 10 + k
    return out;
  };
  // 1.5 periods: u_{k-2} until t_k + T/2, then u_{k-1}; before t = 0: 0 V.
  const auto one_and_a_half = held_sequence(1.5e-3);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(one_and_a_half[k].before_V, k >= 2 ? 10.0 + k - 2 : 0.0) << k;
    EXPECT_EQ(one_and_a_half[k].after_V, k >= 1 ? 10.0 + k - 1 : 0.0) << k;
    EXPECT_DOUBLE_EQ(one_and_a_half[k].switch_offset_s, 0.5e-3);
  }
  // 0.4 periods: u_{k-1}, then u_k from t_k + 0.4 T.
  const auto fraction = held_sequence(0.4e-3);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(fraction[k].before_V, k >= 1 ? 10.0 + k - 1 : 0.0) << k;
    EXPECT_EQ(fraction[k].after_V, 10.0 + k) << k;
  }
  // 2 periods: u_{k-2} over the whole period.
  const auto whole = held_sequence(2.0e-3);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(whole[k].after_V, k >= 2 ? 10.0 + k - 2 : 0.0) << k;
    EXPECT_EQ(whole[k].switch_offset_s, 0.0);
  }
  // None: u_k.
  const auto none = held_sequence(0.0);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(none[k].after_V, 10.0 + k);
}

/// Noise-free, unquantised sensors on wide ranges and an unquantised D/A: what a channel reads
/// is the (delayed) truth itself.
SensorParameters exact_sensors() {
  SensorParameters s;
  s.position = {-1.0, 1.0, 0, 0.0, 0, 0.0};
  s.pressure1 = {-1.0e9, 1.0e9, 0, 0.0, 0, 0.0};
  s.pressure2 = s.pressure1;
  return s;
}

struct Rig {
  double period_s = kPeriod_s;
  int substeps = 2;
  SensorParameters sensors = exact_sensors();
  ActuatorParameters actuator{-10.0, 10.0, 0, 0.0};
  model::ValveDynamics valve = model::ValveDynamics::kStatic;
  PlantIntegrator integrator = PlantIntegrator::kRk4;
};

struct Tick {
  model::PlantState state;
  control::Measurement measurement;
};

/// Drives the rig tick by tick (as Simulator::run does) with the command u(t_k) = `command`
/// for 60 ms; one record per control instant.
std::vector<Tick> drive(const Rig& rig, const std::function<double(double)>& command,
                        double duration_s = 0.06) {
  model::PlantParameters p;
  p.valve.dynamics = rig.valve;
  SimulationSettings settings;
  settings.duration_s = duration_s;
  settings.control_period_s = rig.period_s;
  settings.plant_substeps = rig.substeps;
  settings.adaptive_substeps = false;  // the same sub-step grid in both rigs
  settings.integrator = rig.integrator;
  Simulator simulator(model::Plant{p}, SineReference{0.0, 1.0, 0.0}, Disturbance{}, rig.sensors,
                      rig.actuator, settings, cvode::make_integrator);
  std::vector<Tick> out;
  Stepper stepper(simulator);
  for (std::int64_t k = 0;; ++k) {
    const Simulator::Sample s = stepper.sample();
    out.push_back({stepper.state(), s.measurement});
    if (k == simulator.period_count()) break;
    const double t = static_cast<double>(k) * rig.period_s;
    (void)stepper.actuate(command(t));
    EXPECT_EQ(stepper.advance(), RunStatus::kCompleted);
  }
  return out;
}

/// 1 V from 20 ms on (a whole number of periods of both rigs).
double step_at_20_ms(double t_s) { return t_s >= 0.02 - 1.0e-12 ? 1.0 : 0.0; }

Rig half_period_rig() {
  Rig r;
  r.period_s = 0.5 * kPeriod_s;
  r.substeps = 1;  // the same sub-step h = T/2 as the full-period rig's two
  return r;
}

TEST(FractionalLatency, ACommandStepReachesTheValveOneAndAHalfPeriodsLater) {
  Rig late;
  late.actuator.delay_s = 1.5 * kPeriod_s;
  const std::vector<Tick> fractional = drive(late, step_at_20_ms);
  // The same delay is 3 whole periods at T/2; the half-period rig holds each command for two
  // of its periods. The sub-steps are the same (h = T/2, the switch on a sub-step boundary),
  // so the two rigs integrate the same steps: bit-identical states.
  Rig half = half_period_rig();
  half.actuator.delay_s = 3 * half.period_s;
  const std::vector<Tick> reference = drive(half, step_at_20_ms);
  ASSERT_EQ(reference.size(), 2 * fractional.size() - 1);
  for (std::size_t k = 0; k < fractional.size(); ++k) {
    ASSERT_EQ(fractional[k].state, reference[2 * k].state) << "tick " << k;
  }
  // It arrives when it should: the valve is still shut at t_20 + T (the plant is where the
  // rig without any command is), and open by t_20 + 2T.
  const std::vector<Tick> idle = drive(late, [](double) { return 0.0; });
  EXPECT_EQ(fractional[21].state, idle[21].state);
  EXPECT_GT(fractional[22].state.position() - idle[22].state.position(), 1.0e-7);
  // And one period or two would be another trajectory.
  for (const double wrong : {1.0, 2.0}) {
    Rig other = late;
    other.actuator.delay_s = wrong * kPeriod_s;
    EXPECT_NE(drive(other, step_at_20_ms)[22].state.position(), fractional[22].state.position())
        << wrong;
  }
}

TEST(FractionalLatency, SensorsReadTheTruthOfOneAndAHalfPeriodsAgo) {
  // Position through delay_s alone, the pressures through one whole period plus half a period.
  Rig late;
  late.sensors.position.delay_s = 1.5 * kPeriod_s;
  late.sensors.pressure1.delay_samples = 1;
  late.sensors.pressure1.delay_s = 0.5 * kPeriod_s;
  late.sensors.pressure2 = late.sensors.pressure1;
  const std::vector<Tick> fractional = drive(late, step_at_20_ms);
  Rig half = half_period_rig();
  for (ChannelParameters* c :
       {&half.sensors.position, &half.sensors.pressure1, &half.sensors.pressure2}) {
    c->delay_samples = 3;
  }
  const std::vector<Tick> reference = drive(half, step_at_20_ms);
  // The tap instant t_k - T/2 is a sub-step boundary, where the dense output is the step's end
  // state itself: the readings are those of the whole-period delay at T/2, bit for bit, from
  // the first sample on (before t = 0 the plant rests where it starts).
  for (std::size_t k = 0; k < fractional.size(); ++k) {
    const auto& m = fractional[k].measurement;
    const auto& r = reference[2 * k].measurement;
    ASSERT_EQ(m.position_m, r.position_m) << "tick " << k;
    ASSERT_EQ(m.pressure1_Pa, r.pressure1_Pa) << "tick " << k;
    ASSERT_EQ(m.pressure2_Pa, r.pressure2_Pa) << "tick " << k;
  }
  // The step reaches the valve at t_20: the reading at t_21 is the truth of t_20 - T/2 (still
  // at rest), the one at t_22 that of t_20 + T/2 (moving).
  const std::vector<Tick> idle = drive(late, [](double) { return 0.0; });
  EXPECT_EQ(fractional[21].measurement.position_m, idle[21].measurement.position_m);
  EXPECT_EQ(fractional[21].measurement.pressure1_Pa, idle[21].measurement.pressure1_Pa);
  EXPECT_GT(std::abs(fractional[22].measurement.pressure1_Pa - idle[22].measurement.pressure1_Pa),
            1.0e3);
  EXPECT_GT(fractional[22].measurement.position_m - idle[22].measurement.position_m, 0.0);
}

TEST(FractionalLatency, BothChannelsTogetherAddUp) {
  // 1.5 periods at the actuator and 1.5 at the sensor: the step is seen 3 periods after it was
  // commanded, no earlier.
  Rig late;
  late.actuator.delay_s = 1.5 * kPeriod_s;
  late.sensors.position.delay_s = 1.5 * kPeriod_s;
  const std::vector<Tick> run = drive(late, step_at_20_ms);
  const std::vector<Tick> idle = drive(late, [](double) { return 0.0; });
  for (int k = 0; k <= 23; ++k) {
    ASSERT_EQ(run[k].measurement.position_m, idle[k].measurement.position_m) << k;
  }
  EXPECT_GT(run[24].measurement.position_m - idle[24].measurement.position_m, 1.0e-8);
}

TEST(FractionalLatency, InsideASubStepTheReadingIsTheDenseOutputToItsStatedBound) {
  // 1.3 periods: the tap t_k - 0.3 T lies inside the second sub-step (theta = 0.4), where the
  // reading is RK4's cubic Hermite dense output. Against the truth of a rig at T/10 (h = T/10,
  // the delay 13 whole periods), with a second-order spool so the pressures move fast.
  Rig late;
  late.valve = model::ValveDynamics::kSecondOrder;
  late.sensors.position.delay_s = 1.3 * kPeriod_s;
  late.sensors.pressure1.delay_s = 1.3 * kPeriod_s;
  late.sensors.pressure2.delay_s = 1.3 * kPeriod_s;
  const auto sine = [](double t) { return 2.0 * std::sin(2.0 * M_PI * 20.0 * t); };
  const std::vector<Tick> fractional = drive(late, sine);
  Rig fine;
  fine.valve = late.valve;
  fine.period_s = 0.1 * kPeriod_s;
  fine.substeps = 1;
  for (ChannelParameters* c :
       {&fine.sensors.position, &fine.sensors.pressure1, &fine.sensors.pressure2}) {
    c->delay_samples = 13;
  }
  // The fine rig holds each command of the coarse one for its 10 periods.
  const auto held = [&](double t) {
    return sine(std::floor(t / kPeriod_s + 1.0e-9) * kPeriod_s);
  };
  const std::vector<Tick> truth = drive(fine, held);
  double position_error = 0.0, pressure_error = 0.0, pressure_span = 0.0;
  for (std::size_t k = 2; k < fractional.size(); ++k) {
    const auto& m = fractional[k].measurement;
    const auto& r = truth[10 * k].measurement;
    position_error = std::max(position_error, std::abs(m.position_m - r.position_m));
    pressure_error = std::max(pressure_error, std::abs(m.pressure1_Pa - r.pressure1_Pa));
    pressure_span = std::max(pressure_span, std::abs(r.pressure1_Pa - truth[0].measurement.pressure1_Pa));
  }
  // The bound docs/model.md states: position within 1 nm, pressures within 2e-4 of their
  // excursion (measured: 0.75 nm; 5.9 Pa of 90 kPa).
  EXPECT_LT(position_error, 1.0e-9);
  EXPECT_LT(pressure_error, 2.0e-4 * pressure_span);
  EXPECT_GT(pressure_span, 5.0e4);  // the pressures did move
  // Linear interpolation between the control instants would miss by far more (measured 293 Pa):
  // the test can tell the dense output from a cruder reading.
  double linear_error = 0.0;
  for (std::size_t k = 3; k < fractional.size(); ++k) {
    const double a = fractional[k - 1].state.pressure1(), b = fractional[k - 2].state.pressure1();
    const double linear = a + 0.3 * (b - a);  // t_k - 1.3 T between t_{k-1} and t_{k-2}
    linear_error = std::max(linear_error, std::abs(linear - truth[10 * k].measurement.pressure1_Pa));
  }
  EXPECT_GT(linear_error, 10.0 * pressure_error);
}

TEST(FractionalLatency, AWholeNumberOfPeriodsInSecondsIsTheIntegerDelayBitForBit) {
  Rig seconds;
  seconds.sensors.position.delay_s = 2.0e-3;
  seconds.sensors.pressure1.delay_s = 3.0e-3;  // 2.9999999999999996 periods: snapped
  Rig samples;
  samples.sensors.position.delay_samples = 2;
  samples.sensors.pressure1.delay_samples = 3;
  const auto a = drive(seconds, step_at_20_ms);
  const auto b = drive(samples, step_at_20_ms);
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].state, b[k].state) << k;
    ASSERT_EQ(a[k].measurement.position_m, b[k].measurement.position_m) << k;
    ASSERT_EQ(a[k].measurement.pressure1_Pa, b[k].measurement.pressure1_Pa) << k;
  }
}

TEST(FractionalLatency, TheSensorTapsLeaveThePlantTrajectoryAlone) {
  // The taps interpolate; they do not split the integration: the plant integrates the same
  // steps with and without them.
  Rig late;
  late.sensors.position.delay_s = 0.7 * kPeriod_s;
  late.sensors.pressure2.delay_s = 1.2 * kPeriod_s;
  const auto a = drive(late, step_at_20_ms);
  const auto b = drive(Rig{}, step_at_20_ms);
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k].state, b[k].state) << k;
}

TEST(FractionalLatency, CvodeStopsAtTheSwitchAndTheTaps) {
  // The accuracy reference honours both delays too: against RK4 at h = T/2 on the same rig.
  Rig late;
  late.valve = model::ValveDynamics::kSecondOrder;
  late.actuator.delay_s = 1.5 * kPeriod_s;
  late.sensors.position.delay_s = 1.3 * kPeriod_s;
  late.sensors.pressure1.delay_s = 1.3 * kPeriod_s;
  late.sensors.pressure2.delay_s = 1.3 * kPeriod_s;
  Rig cvode = late;
  cvode.integrator = PlantIntegrator::kCvode;
  const auto a = drive(late, step_at_20_ms);
  const auto b = drive(cvode, step_at_20_ms);
  double position_error = 0.0, pressure_error = 0.0, reading_error = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    position_error = std::max(position_error, std::abs(a[k].state.position() - b[k].state.position()));
    pressure_error = std::max(pressure_error, std::abs(a[k].state.pressure1() - b[k].state.pressure1()));
    reading_error = std::max(reading_error, std::abs(a[k].measurement.pressure1_Pa -
                                                     b[k].measurement.pressure1_Pa));
  }
  // Measured: 2.1 nm, 17 Pa, 16 Pa (RK4's own error at h = T/2).
  EXPECT_LT(position_error, 5.0e-9);
  EXPECT_LT(pressure_error, 100.0);
  EXPECT_LT(reading_error, 100.0);
  // A CVODE run that ignored the actuator delay would be off by the whole step's effect.
  Rig prompt = cvode;
  prompt.actuator.delay_s = 0.0;
  EXPECT_GT(std::abs(drive(prompt, step_at_20_ms)[30].state.position() - b[30].state.position()),
            1.0e-6);
}

TEST(FractionalLatency, ARunWithFractionalDelaysAllocatesNothingAfterConstruction) {
  SensorParameters sensors;  // the rig's noise and A/D
  sensors.position.delay_s = 1.5e-3;
  sensors.pressure1.delay_samples = 1;
  sensors.pressure1.delay_s = 0.3e-3;
  ActuatorParameters actuator;
  actuator.delay_s = 0.6e-3;
  model::PlantParameters p;
  p.valve.dynamics = model::ValveDynamics::kSecondOrder;
  SimulationSettings settings;
  settings.duration_s = 0.5;
  Simulator simulator(model::Plant{p}, SineReference{0.01, 1.0, 0.0}, Disturbance{}, sensors,
                      actuator, settings);
  control::Proportional controller(control::ProportionalGains{}, settings.control_period_s);
  NullObserver observer;
  const testing::AllocationScope scope;
  const RunResult first = simulator.run(controller, observer);
  const RunResult second = simulator.run(controller, observer);
  EXPECT_EQ(scope.allocations(), 0U);
  ASSERT_TRUE(first.ok()) << to_string(first.status);
  EXPECT_EQ(first.final_state, second.final_state);  // reruns are bit-identical
}

TEST(FractionalLatency, TheDelayLinesArePartOfTheLoopMemory) {
  // The sampled-loop analysis perturbs the I/O memory: taps and the actuator's commands are in
  // it, and writing back what was read changes nothing.
  SensorParameters sensors = exact_sensors();
  sensors.position.delay_s = 1.5e-3;       // 1 line value + 1 tap
  sensors.pressure1.delay_samples = 2;     // 2 line values
  ActuatorParameters actuator{-10.0, 10.0, 0, 1.5e-3};  // 2 commands (u_{k-2}, u_{k-1})
  SimulationSettings settings;
  settings.duration_s = 0.01;
  Simulator simulator(model::Plant{model::PlantParameters{}}, SineReference{0.0, 1.0, 0.0},
                      Disturbance{}, sensors, actuator, settings);
  EXPECT_EQ(simulator.sensor_memory_size(), 2U + 2U + 2U);
  Stepper stepper(simulator);
  for (std::int64_t k = 0; k < 5; ++k) {
    (void)stepper.sample();
    stepper.hold(0.5 * static_cast<double>(k));
    ASSERT_EQ(stepper.advance(), RunStatus::kCompleted);
  }
  const model::PlantState x = stepper.state();
  ASSERT_EQ(simulator.sensor_memory_size(), 6U);
  std::array<double, 6> memory{};
  simulator.read_sensor_memory(memory);
  EXPECT_EQ(memory[4], 1.5);  // u_3, then u_4: the commands still to reach the valve
  EXPECT_EQ(memory[5], 2.0);
  // The tap holds the truth of t_5 - T/2: the piston has moved on since.
  EXPECT_NE(memory[1], x.position());
  memory[5] = 7.0;
  simulator.write_sensor_memory(memory);
  std::array<double, 6> again{};
  simulator.read_sensor_memory(again);
  EXPECT_EQ(again, memory);
}

}  // namespace
}  // namespace hydrosteer::sim

namespace hydrosteer::sim {
namespace {

TEST(FractionalLatency, AStepOnATwinSimulatorCarriesTheDelayLinesAcross) {
  // The rt sim backend integrates some periods with a twin's plant (its supply-loss rig) while
  // its own simulator samples: the delay line and the taps stay the run's, so a twin of the
  // same plant gives the run of one simulator alone, bit for bit.
  SensorParameters sensors = exact_sensors();
  sensors.position.delay_s = 1.3e-3;
  ActuatorParameters actuator{-10.0, 10.0, 0, 1.5e-3};
  SimulationSettings settings;
  settings.duration_s = 0.05;
  const model::Plant plant{model::PlantParameters{}};
  const auto make = [&] {
    return Simulator(plant, SineReference{0.0, 1.0, 0.0}, Disturbance{}, sensors, actuator,
                     settings);
  };
  const auto command = [](std::int64_t k) { return k >= 10 ? 1.0 : 0.0; };
  Simulator alone = make();
  Simulator main = make();
  Simulator twin = make();
  Stepper a(alone);
  Stepper b(main);
  for (std::int64_t k = 0; k < 40; ++k) {
    ASSERT_EQ(a.sample().measurement.position_m, b.sample().measurement.position_m) << k;
    a.hold(command(k));
    b.hold(command(k));
    ASSERT_EQ(a.advance(), RunStatus::kCompleted);
    ASSERT_EQ(k >= 12 && k < 20 ? b.advance(twin) : b.advance(), RunStatus::kCompleted);
    ASSERT_EQ(a.state(), b.state()) << k;
  }
}

TEST(FractionalLatency, ScenarioValidationBoundsTheDelayInPeriods) {
  Scenario s;
  s.simulation.control_period_s = 1.0e-4;
  s.simulation.duration_s = 1.0;
  s.sensors.position.delay_s = 1.5;  // 15 000 periods of 0.1 ms
  s.actuator.delay_s = 0.5;          // 5 000: fine
  const std::vector<FieldError> errors = validate(s);
  ASSERT_EQ(errors.size(), 1U);
  EXPECT_EQ(errors[0].key, "sensors.position.delay_s");
  s.actuator.delay_s = 2.0;
  EXPECT_EQ(validate(s).size(), 2U);
}

}  // namespace
}  // namespace hydrosteer::sim
