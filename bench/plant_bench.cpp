/// Plant-side costs: one derivative evaluation, one RK4 sub-step, one control period of plant
/// integration, and the sensor and reference evaluations of one tick.

#include <benchmark/benchmark.h>

#include "hydrosteer/model/plant.hpp"
#include "hydrosteer/sim/integrators.hpp"
#include "hydrosteer/sim/reference.hpp"
#include "hydrosteer/sim/sensors.hpp"
#include "support/allocation_meter.hpp"
#include "support/nominal.hpp"

namespace hydrosteer::bench {
namespace {

/// A state in the middle of a tracking run: moving, chambers loaded, spool open.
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

void report_allocations(benchmark::State& state, const AllocationMeter& meter) {
  state.counters["allocs/iter"] = benchmark::Counter(
      static_cast<double>(meter.allocations()), benchmark::Counter::kAvgIterations);
}

void plant_derivative(benchmark::State& state, model::ValveDynamics dynamics) {
  NominalOptions options;
  model::PlantParameters parameters = nominal_plant_parameters(options);
  parameters.valve.dynamics = dynamics;
  const model::Plant plant{parameters};
  model::PlantState x = moving_state();
  model::PlantInput input{3.0, 250.0};
  const AllocationMeter meter;
  for (auto _ : state) {
    benchmark::DoNotOptimize(x);  // the compiler must assume a new state every call
    benchmark::DoNotOptimize(input);
    model::PlantState rate = plant.derivative(x, input);
    benchmark::DoNotOptimize(rate);
  }
  report_allocations(state, meter);
}

void BM_PlantDerivative_SecondOrderValve(benchmark::State& state) {
  plant_derivative(state, model::ValveDynamics::kSecondOrder);
}
BENCHMARK(BM_PlantDerivative_SecondOrderValve);

void BM_PlantDerivative_StaticValve(benchmark::State& state) {
  plant_derivative(state, model::ValveDynamics::kStatic);
}
BENCHMARK(BM_PlantDerivative_StaticValve);

/// One RK4 sub-step of the full plant (second-order valve; 4 derivative evaluations).
void BM_Rk4SubStep(benchmark::State& state) {
  NominalOptions options;
  options.valve = model::ValveDynamics::kSecondOrder;
  const model::Plant plant{nominal_plant_parameters(options)};
  const double h = 1.0e-3 / sim::SimulationSettings{}.plant_substeps;
  model::PlantState x = moving_state();
  double voltage = 3.0;
  const auto rate = [&plant, &voltage](double, const model::PlantState& s) noexcept {
    return plant.derivative(s, model::PlantInput{voltage, 0.0});
  };
  const AllocationMeter meter;
  for (auto _ : state) {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(voltage);
    model::PlantState next = sim::rk4_step(rate, 0.0, x, h);
    benchmark::DoNotOptimize(next);
  }
  report_allocations(state, meter);
}
BENCHMARK(BM_Rk4SubStep);

/// Simulator::advance_plant: one control period [t_k, t_k+1] of plant integration, with the
/// option's number of sub-steps (argument), disturbance evaluated at every stage; second-order
/// valve.
void BM_AdvancePlantOnePeriod(benchmark::State& state) {
  NominalOptions options;
  options.valve = model::ValveDynamics::kSecondOrder;
  options.plant_substeps = static_cast<int>(state.range(0));
  options.random_force = state.range(1) != 0;
  sim::Simulator simulator = make_nominal_simulator(options);
  const model::PlantState start = moving_state();
  // Inside the force window (1.5-4.5 s) so the random force is actually evaluated.
  const std::int64_t k = 2000;
  const AllocationMeter meter;
  for (auto _ : state) {
    model::PlantState x = start;
    benchmark::DoNotOptimize(x);
    const bool ok = simulator.advance_plant(x, k, 3.0);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(x);
  }
  report_allocations(state, meter);
}
BENCHMARK(BM_AdvancePlantOnePeriod)
    ->ArgNames({"substeps", "random_force"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({4, 0})
    ->Args({sim::SimulationSettings{}.plant_substeps, 1});

/// The three sensor channels of one tick (noise, 16-bit A/D).
void BM_SensorsSample(benchmark::State& state) {
  sim::Sensors sensors(sim::SensorParameters{}, 1.0e-3);
  const model::PlantState x = moving_state();
  const AllocationMeter meter;
  double t = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(t);
    control::Measurement m = sensors.sample(t, x, 0.1);
    benchmark::DoNotOptimize(m);
  }
  report_allocations(state, meter);
}
BENCHMARK(BM_SensorsSample);

/// The nominal multi-sine reference (5 components, r..r''') at one instant.
void BM_ReferenceEvaluate(benchmark::State& state) {
  const sim::Reference reference = sim::MultiSineReference::make(0.02, 0.2, 1.0, 5, 1, 6.0);
  double t = 1.234;
  const AllocationMeter meter;
  for (auto _ : state) {
    benchmark::DoNotOptimize(t);
    control::ReferenceSample r = sim::evaluate(reference, t);
    benchmark::DoNotOptimize(r);
  }
  report_allocations(state, meter);
}
BENCHMARK(BM_ReferenceEvaluate);

}  // namespace
}  // namespace hydrosteer::bench
