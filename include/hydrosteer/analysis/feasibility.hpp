#pragma once
/// \file
/// Feasibility of a reference (and disturbance) for a plant, checked before a run.

#include <string>
#include <vector>

#include "hydrosteer/model/feasibility.hpp"
#include "hydrosteer/sim/disturbance.hpp"
#include "hydrosteer/sim/reference.hpp"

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
  double scan_step_s;                 ///< demand sampled every 0.1 ms (coarser over > 1000 s)
  std::vector<std::string> findings;  ///< human-readable lines, one per check, pass or fail
};

/// Samples the reference (and disturbance) over [0, horizon] and checks it against the plant.
/// The scan is bounded (sim/scan_grid.hpp): over a long horizon its step grows and a finding
/// says so.
[[nodiscard]] FeasibilityReport assess(const model::PlantParameters& parameters,
                                       const sim::Reference& reference,
                                       const sim::Disturbance& disturbance, double horizon_s);

}  // namespace hydrosteer::analysis
