#include "hydrosteer/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hydrosteer/control/proportional.hpp"

namespace hydrosteer::sim {
namespace {

TEST(Simulator, ProportionalLoopTracksASlowSine) {
  const model::Plant plant{model::PlantParameters{}};
  SensorParameters sensors;
  sensors.ideal = true;
  Simulator sim(plant, SineReference{0.01, 0.5, 0.0, 0.0}, Disturbance{}, sensors,
                ActuatorParameters{}, SimulationSettings{});
  control::Proportional controller({400.0, 10.0});
  struct MaxError {
    double value = 0.0;
    void on_tick(const TickRecord& r, std::span<const double>) noexcept {
      if (r.time_s > 0.5) value = std::max(value, std::abs(r.reference.position_m - r.state.position()));
    }
  } observer;
  const RunResult result = sim.run(controller, observer);
  ASSERT_TRUE(result.ok()) << to_string(result.status);
  EXPECT_EQ(result.ticks_recorded, 6001);
  // A proportional valve loop is first order with velocity gain K = k_p * K_v sqrt(p_s) / A
  // (no-load): its error amplitude on a sine is A w / sqrt(w^2 + K^2).
  const auto& p = plant.parameters();
  const double kv = p.valve.discharge_coefficient * p.valve.area_gradient_m *
                    (p.valve.max_spool_travel_m / p.valve.max_control_voltage_V) /
                    std::sqrt(p.fluid.density_kg_per_m3);
  const double loop_gain = 400.0 * kv * std::sqrt(p.fluid.supply_pressure_Pa) / p.cylinder.piston_area_m2;
  const double w = 2.0 * 3.141592653589793 * 0.5;
  const double predicted = 0.01 * w / std::sqrt(w * w + loop_gain * loop_gain);
  EXPECT_NEAR(observer.value / predicted, 1.0, 0.05);
}

}  // namespace
}  // namespace hydrosteer::sim
