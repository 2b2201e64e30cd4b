#include "support/nominal.hpp"

#include "hydrosteer/sim/reference.hpp"

namespace hydrosteer::bench {

model::PlantParameters nominal_plant_parameters(const NominalOptions& options) {
  model::PlantParameters p;
  p.valve.dynamics = options.valve;
  p.load.mass_kg *= options.mass_scale;
  p.fluid.bulk_modulus_Pa *= options.bulk_modulus_scale;
  return p;
}

sim::Simulator make_nominal_simulator(const NominalOptions& options) {
  const model::Plant plant{nominal_plant_parameters(options)};
  // The paper's "random sinusoid" as analysis::paper_reference() defines it: 5 components in
  // 0.2-1 Hz, 29.5 mm peak (Table 3's measured signal; 0.1 m would saturate the valve).
  const sim::MultiSineReference reference =
      sim::MultiSineReference::make(0.0295, 0.2, 1.0, 5, 1, options.duration_s);
  sim::Disturbance disturbance;
  if (options.random_force) {
    const double on_s = 1.5;
    const double off_s = 4.5;
    disturbance.profile = sim::RandomForce::make(1000.0, 0.5, 5.0, 8, options.force_seed, on_s, off_s);
    disturbance.on_s = on_s;
    disturbance.off_s = off_s;
  }
  sim::SensorParameters sensors;
  sensors.seed = options.sensor_seed;
  sim::SimulationSettings settings;
  settings.duration_s = options.duration_s;
  settings.plant_substeps = options.plant_substeps;
  settings.integrator = options.integrator;
  return sim::Simulator(plant, reference, disturbance, sensors, sim::ActuatorParameters{}, settings);
}

}  // namespace hydrosteer::bench
