#include "support/nominal.hpp"

#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/cvode/cvode_integrator.hpp"
#include "hydrosteer/io/scenario_runner.hpp"

namespace hydrosteer::bench {

namespace {
sim::Scenario paper_scenario(const NominalOptions& options) {
  return analysis::paper_scenario(options.random_force
                                      ? analysis::PaperExperiment::kExternalDisturbance
                                      : analysis::PaperExperiment::kNoDisturbance);
}
}  // namespace

model::PlantParameters nominal_plant_parameters(const NominalOptions& options) {
  model::PlantParameters p = paper_scenario(options).plant;
  p.valve.dynamics = options.valve;
  p.load.mass_kg *= options.mass_scale;
  p.fluid.bulk_modulus_Pa *= options.bulk_modulus_scale;
  return p;
}

sim::Simulator make_nominal_simulator(const NominalOptions& options) {
  sim::Scenario scenario = paper_scenario(options);
  if (auto* force = std::get_if<sim::RandomForceSpec>(&scenario.disturbance.profile)) {
    force->seed = options.force_seed;
  }
  scenario.sensors.seed = options.sensor_seed;
  scenario.simulation.duration_s = options.duration_s;
  scenario.simulation.plant_substeps = options.plant_substeps;
  scenario.simulation.integrator = options.integrator;
  // Built exactly as the scenario runner builds it (the paper's multi-sine, 29.5 mm peak).
  return sim::Simulator(model::Plant{nominal_plant_parameters(options)},
                        io::build_reference(scenario.reference, options.duration_s),
                        io::build_disturbance(scenario.disturbance, options.duration_s),
                        scenario.sensors, scenario.actuator, scenario.simulation,
                        &cvode::make_integrator);
}

}  // namespace hydrosteer::bench
