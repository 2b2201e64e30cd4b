/// The hot paths allocate nothing once a run is set up: the plant derivative, an RK4 sub-step,
/// one control period of plant integration, and a whole closed-loop run with the NullObserver.
/// This is what makes a run's memory independent of its length, and what the real-time loop
/// needs. (A guard, not a timing: the benchmarks in bench/ measure the speed.)

#include <gtest/gtest.h>

#include <cstdint>

#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/model/plant.hpp"
#include "hydrosteer/sim/disturbance.hpp"
#include "hydrosteer/sim/integrators.hpp"
#include "hydrosteer/sim/reference.hpp"
#include "hydrosteer/sim/simulator.hpp"
#include "support/allocation_counter.hpp"

namespace hydrosteer::sim {
namespace {

using testing::AllocationScope;

model::PlantParameters second_order_plant() {
  model::PlantParameters p;
  p.valve.dynamics = model::ValveDynamics::kSecondOrder;
  return p;
}

/// A state where every branch of the flow law is live: moving, loaded, spool open.
model::PlantState moving_state() {
  model::PlantState x;
  x.position() = 0.012;
  x.velocity() = 0.03;
  x.pressure1() = 9.0e6;
  x.pressure2() = 6.2e6;
  x.spool_position() = 2.1e-3;
  x.spool_velocity() = 0.04;
  return x;
}

/// The most demanding configuration of one run: noisy sensors with delay and low-pass,
/// a multi-sine reference and a random force (both hold vectors built at configure time).
Simulator make_simulator(const model::PlantParameters& parameters, PlantIntegrator integrator,
                         double duration_s) {
  SensorParameters sensors;
  sensors.position.delay_samples = 2;
  sensors.position.lowpass_cutoff_Hz = 25.0;
  Disturbance disturbance;
  disturbance.profile = RandomForce::make(1000.0, 0.5, 5.0, 8, 7, 0.05, duration_s);
  disturbance.on_s = 0.05;
  SimulationSettings settings;
  settings.duration_s = duration_s;
  settings.integrator = integrator;
  return Simulator(model::Plant{parameters}, MultiSineReference::make(0.02, 0.2, 1.0, 5, 1, duration_s),
                   disturbance, sensors, ActuatorParameters{}, settings);
}

TEST(HotPathAllocation, PlantDerivativeAllocatesNothing) {
  for (const auto dynamics : {model::ValveDynamics::kStatic, model::ValveDynamics::kSecondOrder}) {
    model::PlantParameters p;
    p.valve.dynamics = dynamics;
    const model::Plant plant{p};
    model::PlantState x = moving_state();
    double checksum = 0.0;
    const AllocationScope scope;
    for (int i = 0; i < 100; ++i) {
      x.position() = 1.0e-4 * i;
      checksum += plant.derivative(x, model::PlantInput{3.0, 200.0}).sum();
      plant.constrain(x, model::PlantInput{3.0, 200.0});
    }
    EXPECT_EQ(scope.allocations(), 0U) << model::to_string(dynamics);
    EXPECT_TRUE(std::isfinite(checksum));
  }
}

TEST(HotPathAllocation, Rk4SubStepAllocatesNothing) {
  const model::Plant plant{second_order_plant()};
  const auto rate = [&plant](double, const model::PlantState& s) noexcept {
    return plant.derivative(s, model::PlantInput{3.0, 0.0});
  };
  model::PlantState x = moving_state();
  const AllocationScope scope;
  for (int i = 0; i < 100; ++i) x = rk4_step(rate, 0.0, x, 2.5e-4);
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_TRUE(std::isfinite(x.position()));
}

TEST(HotPathAllocation, AdvancePlantAllocatesNothing) {
  for (const auto integrator : {PlantIntegrator::kRk4, PlantIntegrator::kEuler}) {
    Simulator simulator = make_simulator(second_order_plant(), integrator, 1.0);
    model::PlantState x = moving_state();
    bool ok = true;
    const AllocationScope scope;
    for (std::int64_t k = 0; k < 200; ++k) ok = simulator.advance_plant(x, k, 2.0) && ok;
    EXPECT_EQ(scope.allocations(), 0U);
    EXPECT_TRUE(ok);
  }
}

TEST(HotPathAllocation, ClosedLoopRunAllocatesNothingAfterConstruction) {
  for (const auto dynamics : {model::ValveDynamics::kStatic, model::ValveDynamics::kSecondOrder}) {
    model::PlantParameters p;
    p.valve.dynamics = dynamics;
    Simulator simulator = make_simulator(p, PlantIntegrator::kRk4, 0.5);
    control::Proportional controller(control::ProportionalGains{}, simulator.settings().control_period_s);
    NullObserver observer;
    const AllocationScope scope;
    const RunResult first = simulator.run(controller, observer);
    const RunResult second = simulator.run(controller, observer);  // a rerun reuses everything
    EXPECT_EQ(scope.allocations(), 0U) << model::to_string(dynamics);
    ASSERT_TRUE(first.ok()) << to_string(first.status);
    EXPECT_EQ(first.ticks_recorded, simulator.period_count() + 1);
    EXPECT_EQ(first.final_state, second.final_state);  // reruns are bit-identical
  }
}

}  // namespace
}  // namespace hydrosteer::sim
