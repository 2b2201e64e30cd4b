#include "support/nominal.hpp"

#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/cvode/cvode_integrator.hpp"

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

sim::Assembly nominal_assembly(const NominalOptions& options) {
  sim::Scenario scenario = paper_scenario(options);
  if (auto* force = std::get_if<sim::RandomForceSpec>(&scenario.disturbance.profile)) {
    force->seed = options.force_seed;
  }
  scenario.sensors.seed = options.sensor_seed;
  scenario.simulation.duration_s = options.duration_s;
  scenario.simulation.plant_substeps = options.plant_substeps;
  scenario.simulation.integrator = options.integrator;
  // The controllers keep the paper's nominal plant when the true plant varies (as in 4.2.2).
  scenario.design_plant = nominal_plant_parameters(NominalOptions{});
  scenario.plant = nominal_plant_parameters(options);
  return sim::Assembly(std::move(scenario), {}, &cvode::make_integrator);
}

sim::Simulator make_nominal_simulator(const NominalOptions& options) {
  return nominal_assembly(options).simulator();
}

}  // namespace hydrosteer::bench
