// The simulator's plant step: determinism of whole runs and the stop on a non-finite state.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/model/plant.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::sim {
namespace {

struct FullTrace {
  std::vector<double> values;
  void on_tick(const TickRecord& r, std::span<const double> signals) noexcept {
    values.push_back(r.time_s);
    for (int i = 0; i < model::PlantState::kSize; ++i) values.push_back(r.state[i]);
    values.push_back(r.measurement.position_m);
    values.push_back(r.measurement.pressure1_Pa);
    values.push_back(r.measurement.pressure2_Pa);
    values.push_back(r.command.voltage_V);
    values.push_back(r.applied_voltage_V);
    values.push_back(r.disturbance.force_N);
    for (double s : signals) values.push_back(s);
  }
};

Simulator noisy_simulator(std::uint64_t seed) {
  const model::Plant plant{model::PlantParameters{}};
  SensorParameters sensors;  // realistic: noise, 16-bit A/D
  sensors.seed = seed;
  SimulationSettings settings;
  settings.duration_s = 2.0;
  return Simulator(plant, SineReference{0.02, 1.0, 0.0, 0.0},
                   Disturbance{RandomForce::make(1000.0, 0.5, 5.0, 8, 7, 0.5, 1.5), 0.5, 1.5},
                   sensors, ActuatorParameters{}, settings);
}

bool bit_identical(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(PlantStep, SameInputsGiveBitIdenticalTraces) {
  control::Proportional controller({400.0, 10.0}, 1.0e-3);
  Simulator first = noisy_simulator(11);
  FullTrace a, b, c;
  ASSERT_TRUE(first.run(controller, a).ok());
  ASSERT_TRUE(first.run(controller, b).ok());  // the same simulator again (re-seeded)
  Simulator second = noisy_simulator(11);       // and an independent one
  ASSERT_TRUE(second.run(controller, c).ok());
  EXPECT_TRUE(bit_identical(a.values, b.values));
  EXPECT_TRUE(bit_identical(a.values, c.values));
  // The check is not vacuous: another noise seed changes the trace.
  FullTrace d;
  Simulator other = noisy_simulator(12);
  ASSERT_TRUE(other.run(controller, d).ok());
  EXPECT_FALSE(bit_identical(a.values, d.values));
}

/// A controller that turns pathological after 0.3 s: it returns NaN.
struct NanAfter {
  static constexpr std::array<std::string_view, 1> kSignalNames{"calls"};
  double calls = 0.0;
  void reset() noexcept { calls = 0.0; }
  [[nodiscard]] double control_period_s() const noexcept { return SimulationSettings{}.control_period_s; }
  [[nodiscard]] std::int64_t dropped_samples() const noexcept { return 0; }
  control::Command update(const control::Measurement& m, const control::ReferenceSample&) noexcept {
    calls += 1.0;
    return {m.time_s > 0.3 ? std::numeric_limits<double>::quiet_NaN() : 1.0,
            control::Fault::kNone, false};
  }
  [[nodiscard]] std::array<double, 1> signals() const noexcept { return {calls}; }
};

TEST(PlantStep, NanCommandIsNulledAtTheValveAndTheStateStaysFinite) {
  const model::Plant plant{model::PlantParameters{}};
  SensorParameters sensors;
  sensors.ideal = true;
  SimulationSettings settings;
  settings.duration_s = 0.6;
  Simulator simulator(plant, SineReference{}, Disturbance{}, sensors, ActuatorParameters{}, settings);
  NanAfter controller;
  struct Applied {
    double last = 1.0;
    void on_tick(const TickRecord& r, std::span<const double>) noexcept { last = r.applied_voltage_V; }
  } applied;
  const RunResult result = simulator.run(controller, applied);
  EXPECT_TRUE(result.ok());
  // Null is what the D/A makes of 0 V (within half an LSB of it).
  EXPECT_EQ(applied.last, actuate(0.0, ActuatorParameters{}));
  EXPECT_LE(std::abs(applied.last), 0.5 * 20.0 / 4095.0 + 1e-12);
  for (int i = 0; i < model::PlantState::kSize; ++i) EXPECT_TRUE(std::isfinite(result.final_state[i]));
}

TEST(PlantStep, NonFiniteStateStopsTheRunAndReportsTimeAndState) {
  // A sampled load force with an infinite sample at 0.25 s: the acceleration becomes
  // non-finite in the plant step over [0.25, 0.251).
  const model::Plant plant{model::PlantParameters{}};
  SensorParameters sensors;
  sensors.ideal = true;
  SimulationSettings settings;
  settings.duration_s = 1.0;
  SampledForce force;
  force.sample_period_s = 0.05;
  force.forces_N = std::vector<double>(21, 0.0);
  force.forces_N[5] = std::numeric_limits<double>::infinity();
  Simulator simulator(plant, SineReference{}, Disturbance{force}, sensors, ActuatorParameters{},
                      settings);
  control::Proportional controller({400.0, 10.0}, 1.0e-3);
  struct States {
    std::vector<double> values;
    void on_tick(const TickRecord& r, std::span<const double>) noexcept {
      for (int i = 0; i < model::PlantState::kSize; ++i) values.push_back(r.state[i]);
    }
  } trace;
  const RunResult result = simulator.run(controller, trace);
  EXPECT_EQ(result.status, RunStatus::kNonFiniteState);
  EXPECT_FALSE(result.ok());
  // Linear interpolation towards the bad sample makes the force infinite from just after
  // 0.20 s, so the first period whose RK4 stages see it ends at 0.200 s or 0.201 s (the last
  // stage of [0.199, 0.2] evaluates the force at t = 0.2 up to rounding): the stop time names
  // that instant.
  EXPECT_GE(result.stop_time_s, 0.2 - 1e-12);
  EXPECT_LE(result.stop_time_s, 0.201 + 1e-12);
  bool any_nonfinite = false;
  for (int i = 0; i < model::PlantState::kSize; ++i) any_nonfinite |= !std::isfinite(result.final_state[i]);
  EXPECT_TRUE(any_nonfinite);
  // The trace up to the failure is kept: one record per instant before it, all states finite.
  EXPECT_EQ(result.ticks_recorded, std::llround(result.stop_time_s / 1.0e-3));
  EXPECT_EQ(trace.values.size(), static_cast<std::size_t>(result.ticks_recorded) * 6u);
  ASSERT_FALSE(trace.values.empty());
  for (double v : trace.values) EXPECT_TRUE(std::isfinite(v));
}

}  // namespace
}  // namespace hydrosteer::sim
