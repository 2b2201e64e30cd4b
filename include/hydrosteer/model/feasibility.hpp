#pragma once
/// \file
/// Consistency and feasibility of a parameter set and of a reference, checked before a run:
/// a reference the actuator cannot follow is reported up front, not discovered as a bad result.
/// This header covers the plant alone; analysis/feasibility.hpp checks a reference against it.
/// (Implemented in src/model/feasibility.cpp; the figures are derived in docs/model.md.)

#include "hydrosteer/model/parameters.hpp"

namespace hydrosteer::model {

/// Figures of merit of the plant alone.
struct PlantCapability {
  double rated_flow_m3_per_s;            ///< at full opening and 7 MPa total valve drop
  double no_load_flow_m3_per_s;          ///< at full opening, p_L = 0, supply p_s
  double max_no_load_velocity_m_per_s;   ///< no_load_flow / A
  double max_force_N;                    ///< (p_s - p_r) A, stall force
  double hydraulic_natural_frequency_rad_per_s;  ///< sqrt(4 beta A^2 / (V_t m)), centred
  double hydraulic_damping_ratio;        ///< from B and leakage, linearised at the centre
  double max_amplitude_at_1Hz_m;         ///< largest 1 Hz sine amplitude the valve can follow
  double dead_volume_m3;                 ///< per chamber at its end stop
};

/// Capability figures of the parameter set.
[[nodiscard]] PlantCapability assess_plant(const PlantParameters& parameters);

}  // namespace hydrosteer::model
