#pragma once
/// \file
/// Double-rod cylinder chambers: volumes and pressure rates from flow continuity.
/// Paper eqs. (5)-(6), with the second chamber's external leakage C_ep * p_2 (the paper
/// prints C_ep * p_1, a typo: the seal of chamber 2 leaks at chamber 2's pressure).

#include "hydrosteer/model/parameters.hpp"

namespace hydrosteer::model::cylinder {

/// Volume of each chamber with the piston centred: V_0 = V_t / 2, m^3.
[[nodiscard]] inline double centred_chamber_volume_m3(const CylinderParameters& c) noexcept {
  return 0.5 * c.total_volume_m3;
}

/// Dead volume left in a chamber when the piston sits on its end stop, m^3.
[[nodiscard]] inline double dead_volume_m3(const CylinderParameters& c) noexcept {
  return centred_chamber_volume_m3(c) - c.piston_area_m2 * 0.5 * c.stroke_m;
}

/// Chamber volumes V_1 = V_0 + A x_p and V_2 = V_0 - A x_p, m^3.
struct ChamberVolumes {
  double chamber1_m3;
  double chamber2_m3;
};

[[nodiscard]] inline ChamberVolumes chamber_volumes(double position_m,
                                                    const CylinderParameters& c) noexcept {
  const double v0 = centred_chamber_volume_m3(c);
  return {v0 + c.piston_area_m2 * position_m, v0 - c.piston_area_m2 * position_m};
}

/// Pressure rates of both chambers, Pa/s.
struct PressureRates {
  double chamber1_Pa_per_s;
  double chamber2_Pa_per_s;
};

/// Flow continuity in each chamber (eqs. 5 and 6 solved for the pressure rates):
///   V_1/beta p_1' = Q_1 - A v - C_ip (p_1 - p_2) - C_ep p_1
///   V_2/beta p_2' = A v - Q_2 + C_ip (p_1 - p_2) - C_ep p_2
/// Q_1 flows into chamber 1, Q_2 out of chamber 2 (towards the valve).
[[nodiscard]] inline PressureRates pressure_rates(double velocity_m_per_s, double p1_Pa,
                                                  double p2_Pa, ChamberVolumes volumes,
                                                  double q_into_1, double q_out_of_2,
                                                  const CylinderParameters& c,
                                                  double bulk_modulus_Pa) noexcept {
  const double swept = c.piston_area_m2 * velocity_m_per_s;
  const double internal = c.internal_leakage_m3_per_s_Pa * (p1_Pa - p2_Pa);
  const double net1 = q_into_1 - swept - internal - c.external_leakage_m3_per_s_Pa * p1_Pa;
  const double net2 = swept - q_out_of_2 + internal - c.external_leakage_m3_per_s_Pa * p2_Pa;
  return {bulk_modulus_Pa * net1 / volumes.chamber1_m3,
          bulk_modulus_Pa * net2 / volumes.chamber2_m3};
}

/// Cavitation bound: a chamber at or below the lowest pressure cannot fall further.
[[nodiscard]] inline double bounded_pressure_rate(double pressure_Pa, double rate_Pa_per_s,
                                                  double lowest_Pa) noexcept {
  return (pressure_Pa <= lowest_Pa && rate_Pa_per_s < 0.0) ? 0.0 : rate_Pa_per_s;
}

}  // namespace hydrosteer::model::cylinder
