#pragma once
/// \file
/// Servo valve: orifice flows of a critically centred four-way valve and the spool dynamics.
/// Pure functions of pressures, spool position and parameters (no state, no side effects).
///
/// Orifice law for one metering edge (turbulent, paper eq. 1 per edge):
///   Q = C_d * w * x * sqrt(2 * dp / rho) * sgn(dp)
/// The paper's eq. (1) is written for the load flow of the whole valve. With supply p_s,
/// return 0 and a symmetric valve, each edge sees (p_s - sgn(x_v) p_L)/2 in steady state, so
///   Q_L = C_d * w * x_v * sqrt((p_s - sgn(x_v) p_L) / rho)
/// without the factor 1/2 the paper prints (see docs/model.md, "Valve flow"). hydrosteer
/// integrates the per-edge law, and the design model uses the load-flow form with the same
/// gain, so both are consistent by construction.
///
/// Below `laminar_transition_pressure_Pa` the square root is replaced by the odd cubic
///   Q = K x sqrt(dp_t) (5/4 r - 1/4 r^3),  r = dp / dp_t,
/// which matches the turbulent law's value and slope at |dp| = dp_t. This keeps the flow
/// Lipschitz in dp (finite stiffness at zero drop), which the ODE needs.

#include <cmath>

#include "hydrosteer/model/parameters.hpp"

namespace hydrosteer::model::valve {

/// Turbulent flow gain of one edge per metre of opening: C_d * w * sqrt(2 / rho),
/// in m^3/(s * m * sqrt(Pa)).
[[nodiscard]] inline double edge_flow_gain(const ValveParameters& valve,
                                           const FluidParameters& fluid) noexcept {
  return valve.discharge_coefficient * valve.area_gradient_m *
         std::sqrt(2.0 / fluid.density_kg_per_m3);
}

/// Flow through one metering edge, m^3/s, from the high side to the low side of `dp`.
/// `conductance` is edge_flow_gain * opening (>= 0), `dp` the pressure drop across the edge.
[[nodiscard]] inline double edge_flow(double conductance, double dp,
                                      double transition_Pa) noexcept {
  const double magnitude = std::abs(dp);
  if (magnitude >= transition_Pa) {
    return std::copysign(conductance * std::sqrt(magnitude), dp);
  }
  const double r = dp / transition_Pa;
  return conductance * std::sqrt(transition_Pa) * (1.25 * r - 0.25 * r * r * r);
}

/// d(edge_flow)/d(dp), m^3/(s*Pa): C / (2 sqrt|dp|) when turbulent, the cubic's slope
/// C sqrt(dp_t) (5/4 - 3/4 r^2) / dp_t in the laminar region (largest, 5/4 C / sqrt(dp_t), at 0).
[[nodiscard]] inline double edge_flow_slope(double conductance, double dp,
                                            double transition_Pa) noexcept {
  const double magnitude = std::abs(dp);
  if (magnitude >= transition_Pa) return 0.5 * conductance / std::sqrt(magnitude);
  const double r = dp / transition_Pa;
  return conductance * (1.25 - 0.75 * r * r) / std::sqrt(transition_Pa);
}

/// Port flows of the valve for a spool position.
struct PortFlows {
  double into_chamber1_m3_per_s;    ///< Q_1: valve port A to chamber 1
  double out_of_chamber2_m3_per_s;  ///< Q_2: chamber 2 to valve port B
};

/// Critically centred four-way valve: x_v > 0 opens P->A and B->T, x_v < 0 opens P->B and
/// A->T; x_v = 0 closes all edges (zero lap). `spool_position_m` must already be limited to the
/// travel.
[[nodiscard]] inline PortFlows port_flows(double spool_position_m, double p1_Pa, double p2_Pa,
                                          double edge_gain, const FluidParameters& fluid,
                                          double transition_Pa) noexcept {
  const double ps = fluid.supply_pressure_Pa;
  const double pr = fluid.return_pressure_Pa;
  const double conductance = edge_gain * std::abs(spool_position_m);
  if (spool_position_m >= 0.0) {
    return {edge_flow(conductance, ps - p1_Pa, transition_Pa),
            edge_flow(conductance, p2_Pa - pr, transition_Pa)};
  }
  return {-edge_flow(conductance, p1_Pa - pr, transition_Pa),
          -edge_flow(conductance, ps - p2_Pa, transition_Pa)};
}

/// Spool gain k_xv = x_v,max / u_max, m/V (paper eq. 3).
[[nodiscard]] inline double spool_gain_m_per_V(const ValveParameters& valve) noexcept {
  return valve.max_spool_travel_m / valve.max_control_voltage_V;
}

/// Command voltage limited to the amplifier range, V.
[[nodiscard]] inline double saturate_command(double command_V,
                                             const ValveParameters& valve) noexcept {
  const double limit = valve.max_control_voltage_V;
  if (!(command_V == command_V)) return 0.0;  // NaN: the amplifier outputs zero
  return command_V > limit ? limit : (command_V < -limit ? -limit : command_V);
}

/// Spool acceleration of the second-order valve, m/s^2:
///   x_v'' = w_v^2 (k_xv u - x_v) - 2 zeta w_v x_v'.
[[nodiscard]] inline double spool_acceleration(double spool_position_m,
                                               double spool_velocity_m_per_s,
                                               double saturated_command_V,
                                               const ValveParameters& valve) noexcept {
  const double wn = valve.natural_frequency_rad_per_s;
  const double target = spool_gain_m_per_V(valve) * saturated_command_V;
  return wn * wn * (target - spool_position_m) -
         2.0 * valve.damping_ratio * wn * spool_velocity_m_per_s;
}

/// Spool velocity the valve can reach, m/s: `spool_velocity_m_per_s` limited to
/// +-spool_velocity_limit_m_per_s (0: no limit, the velocity passes unchanged).
///
/// Why a limit: the main spool of a servo or proportional valve is moved by the flow of its
/// pilot stage (or the current of its solenoid driver) acting on the spool's end area; that
/// flow saturates, so the spool cannot move faster than Q_pilot,max / A_spool. A sine of spool
/// amplitude A at frequency f needs a peak velocity 2 pi f A: below the limit the valve is the
/// linear second order, above it the spool slews and the response falls with amplitude. This
/// is why servo-valve data sheets (ISO 10770-1 tests) print a lower frequency response at 90 %
/// than at 5 % of the rated input (docs/model.md, "Spool velocity limit").
[[nodiscard]] inline double limit_spool_velocity(double spool_velocity_m_per_s,
                                                 const ValveParameters& valve) noexcept {
  const double limit = valve.spool_velocity_limit_m_per_s;
  if (!(limit > 0.0)) return spool_velocity_m_per_s;
  return spool_velocity_m_per_s > limit
             ? limit
             : (spool_velocity_m_per_s < -limit ? -limit : spool_velocity_m_per_s);
}

/// Rates of the second-order spool's state {x_v, v_v}.
struct SpoolRates {
  double position_m_per_s;   ///< x_v'
  double velocity_m_per_s2;  ///< v_v'
};

/// The spool's ODE with its velocity limit (the one place both the plant and identification's
/// spool read it):
///   x_v' = sat(v_v),  v_v' = w_v^2 (k_xv u - x_v) - 2 zeta w_v v_v, except that at the limit
///   (|v_v| >= v_max) an acceleration pushing the velocity further out is zero,
/// so the velocity state stays at the limit while the pilot stage is saturated (no wind-up) and
/// leaves it as soon as the second order asks for less. With no limit (v_max = 0) or below it
/// this is `spool_acceleration` exactly, the same operations in the same order.
[[nodiscard]] inline SpoolRates spool_rates(double spool_position_m, double spool_velocity_m_per_s,
                                            double saturated_command_V,
                                            const ValveParameters& valve) noexcept {
  double acceleration =
      spool_acceleration(spool_position_m, spool_velocity_m_per_s, saturated_command_V, valve);
  const double velocity = limit_spool_velocity(spool_velocity_m_per_s, valve);
  const double limit = valve.spool_velocity_limit_m_per_s;
  if (limit > 0.0 && ((spool_velocity_m_per_s >= limit && acceleration > 0.0) ||
                      (spool_velocity_m_per_s <= -limit && acceleration < 0.0))) {
    acceleration = 0.0;
  }
  return {velocity, acceleration};
}

/// Projects the second-order spool's state onto its admissible set after an integration step:
/// at a mechanical stop (|x_v| > travel) it stays there and stops moving outwards; its velocity
/// is within the velocity limit.
inline void constrain_spool(double& spool_position_m, double& spool_velocity_m_per_s,
                            const ValveParameters& valve) noexcept {
  const double travel = valve.max_spool_travel_m;
  if (spool_position_m > travel) {
    spool_position_m = travel;
    if (spool_velocity_m_per_s > 0.0) spool_velocity_m_per_s = 0.0;
  } else if (spool_position_m < -travel) {
    spool_position_m = -travel;
    if (spool_velocity_m_per_s < 0.0) spool_velocity_m_per_s = 0.0;
  }
  spool_velocity_m_per_s = limit_spool_velocity(spool_velocity_m_per_s, valve);
}

/// Rated no-load flow of the valve at full opening with the given total valve drop, m^3/s
/// (two edges in series, each taking half the drop).
[[nodiscard]] inline double rated_flow_m3_per_s(const ValveParameters& valve,
                                                const FluidParameters& fluid,
                                                double total_valve_drop_Pa) noexcept {
  return edge_flow_gain(valve, fluid) * valve.max_spool_travel_m *
         std::sqrt(0.5 * total_valve_drop_Pa);
}

}  // namespace hydrosteer::model::valve
