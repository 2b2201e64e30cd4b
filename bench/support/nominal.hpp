#pragma once
/// \file
/// The run every closed-loop benchmark measures: the paper's nominal tracking experiment
/// (analysis::paper_scenario, Section 4.2.1: a "random sinusoid" of 29.5 mm peak, 6 s, 1 kHz
/// control as on the xPC target) on the full plant, with the rig's sensors (noise, 16-bit A/D)
/// and the 12-bit D/A, built by the one assembly (sim/assembly.hpp) that `simulate` and
/// `reproduce` use. Options vary what a Monte-Carlo batch varies: mass, bulk modulus, the random
/// force (Section 4.2.3) and its seed; and the valve model. The controllers keep the nominal
/// design plant whatever the true plant is.

#include <cstdint>

#include <variant>

#include "hydrosteer/model/parameters.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::bench {

struct NominalOptions {
  double duration_s = 6.0;
  /// Plant sub-steps per control period; the library default is the step the physics tests
  /// pin to the CVODE reference (position within 1 um).
  int plant_substeps = sim::SimulationSettings{}.plant_substeps;
  sim::PlantIntegrator integrator = sim::PlantIntegrator::kRk4;
  /// The paper's model is the static valve (eq. 3); the second-order spool is the richer plant.
  model::ValveDynamics valve = model::ValveDynamics::kStatic;
  double mass_scale = 1.0;           ///< multiplies LoadParameters::mass_kg
  double bulk_modulus_scale = 1.0;   ///< multiplies FluidParameters::bulk_modulus_Pa
  /// The paper's third experiment (4.2.3): a random force of 1000 N from 1.5 s to 4.5 s.
  bool random_force = false;
  std::uint64_t force_seed = 7;
  std::uint64_t sensor_seed = 1;
};

/// Table-1 plant (corrected) with the option's valve model and variations.
[[nodiscard]] model::PlantParameters nominal_plant_parameters(const NominalOptions& options);

/// The assembly of one nominal run (true plant varied by the options, design plant nominal).
[[nodiscard]] sim::Assembly nominal_assembly(const NominalOptions& options = {});

/// Simulator for one nominal run (configure phase: allocates; the run does not).
[[nodiscard]] sim::Simulator make_nominal_simulator(const NominalOptions& options = {});

/// Controller C built from `gains` by the assembly (designed on the nominal plant, at the
/// scenario's 1 kHz).
template <class C, class Gains>
[[nodiscard]] C nominal_controller(const Gains& gains, const NominalOptions& options = {}) {
  return std::get<C>(nominal_assembly(options).controller(gains));
}

}  // namespace hydrosteer::bench
