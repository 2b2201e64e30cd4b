#pragma once
/// \file
/// Feasibility of a reference (and disturbance) for a plant, checked before a run.

#include <string>
#include <vector>

#include "hydrosteer/model/feasibility.hpp"
#include "hydrosteer/sim/disturbance.hpp"
#include "hydrosteer/sim/reference.hpp"

namespace hydrosteer::sim {
struct SimulationSettings;  // sim/simulator.hpp
}  // namespace hydrosteer::sim

namespace hydrosteer::analysis {

/// Peak demands of a reference over a horizon, and what they need from the actuator.
struct ReferenceDemand {
  double peak_position_m;
  double peak_velocity_m_per_s;
  double peak_acceleration_m_per_s2;
  double peak_required_flow_m3_per_s;     ///< A |v| + leakage at the required load pressure
  double peak_required_load_pressure_Pa;  ///< max |m a + B v + k_s x + F_L| / A
  double valve_utilisation;   ///< max over time of required / available flow (> 1: infeasible)
  double stroke_utilisation;  ///< peak |position| / (stroke / 2)
};

struct FeasibilityReport {
  model::PlantCapability plant;
  ReferenceDemand reference;
  bool feasible;                      ///< every check passed
  /// The run's plant step resolves the modes that are stiff in every state (the centred
  /// pressures', the spool's) for RK4; false: the run would diverge (assess_scenario's finding;
  /// `assess` alone knows no step and leaves it true). Part of `feasible`.
  bool integration_stable = true;
  double scan_step_s;                 ///< demand sampled every 0.1 ms (coarser over > 1000 s)
  std::vector<std::string> findings;  ///< human-readable lines, one per check, pass or fail
};

/// Samples the reference (and disturbance) over [0, horizon] and checks it against the plant.
/// The scan is bounded (sim/scan_grid.hpp): over a long horizon its step grows and a finding
/// says so.
[[nodiscard]] FeasibilityReport assess(const model::PlantParameters& parameters,
                                       const sim::Reference& reference,
                                       const sim::Disturbance& disturbance, double horizon_s);

/// Adds to `report` (of `assess`, whose plant figures it reads) what the run's plant step implies for the
/// modes stiff in every state (the centred pressures', the spool's) under RK4: a FAIL line, and
/// integration_stable and feasible false, when even the run's most sub-steps (max_plant_substeps
/// when adaptive, else plant_substeps) leave the step beyond RK4's stability limit; an ok line
/// when the spool's mode is the binding one. Nothing for other integrators or the usual case.
void assess_plant_step(FeasibilityReport& report, const sim::SimulationSettings& settings);

}  // namespace hydrosteer::analysis
