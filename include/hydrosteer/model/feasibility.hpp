#pragma once
/// \file
/// Consistency and feasibility of a parameter set and of a reference, checked before a run:
/// a reference the actuator cannot follow is reported up front, not discovered as a bad result.
/// This header covers the plant alone; analysis/feasibility.hpp checks a reference against it.
/// (Implemented in src/model/feasibility.cpp; the figures are derived in docs/model.md,
/// "Feasibility".)

#include "hydrosteer/model/parameters.hpp"

namespace hydrosteer::model {

/// Total valve drop at which servo and proportional valves are rated (ISO 10770-1: 7 MPa,
/// 3.5 MPa per metering edge). The DLHZO-TES-PS-040 class valve passes 40 L/min there.
inline constexpr double kRatedValveDrop_Pa = 7.0e6;

/// Figures of merit of the plant alone.
struct PlantCapability {
  double rated_flow_m3_per_s;            ///< at full opening and 7 MPa total valve drop
  double no_load_flow_m3_per_s;          ///< at full opening, p_L = 0, supply p_s
  double max_no_load_velocity_m_per_s;   ///< no_load_flow / A
  double max_force_N;                    ///< (p_s - p_r) A, stall force
  /// sqrt((4 beta A^2 / V_t + k_s) / m): piston centred, valve closed (k_s = 0 on the rig).
  double hydraulic_natural_frequency_rad_per_s;
  /// (B/m + 4 beta C_tp/V_t) / (2 omega_h): viscous damping and leakage linearised at the
  /// centre (critically centred valve at null: flow-pressure coefficient K_c = 0).
  double hydraulic_damping_ratio;
  /// Largest 1 Hz sine amplitude the fully open valve can follow, including the load pressure
  /// the motion itself needs (inertia, damping, stiffness) and the leakage it drives.
  double max_amplitude_at_1Hz_m;
  double dead_volume_m3;                 ///< per chamber at its end stop
  /// Stiffest eigenvalue magnitude of the pressure dynamics: a fully open edge in its laminar
  /// region (drop ~ 0) feeding the centred chamber V_t/2, 1/s (`laminar_pressure_rate_per_s`).
  double laminar_eigenvalue_centred_per_s;
  /// The same for a chamber reduced to its dead volume (piston on the opposite end stop), 1/s.
  double laminar_eigenvalue_at_end_stop_per_s;
  /// Largest stable RK4 step for the centred chamber: kRk4RealStabilityLimit / eigenvalue, s.
  double rk4_max_step_centred_s;
  /// Largest stable RK4 step with the chamber at its dead volume, s.
  double rk4_max_step_at_end_stop_s;
  /// Largest eigenvalue magnitude of the spool's own dynamics, 1/s (`spool_stiffness_per_s`;
  /// 0 for the static valve). Independent of the state: every period's step must resolve it.
  double spool_eigenvalue_per_s;
  /// Largest stable RK4 step for the spool's eigenvalues (`rk4_max_step_s` along their
  /// direction in the complex plane), s; +inf for the static valve.
  double rk4_max_step_spool_s;
};

/// Where the stability region of classical RK4 crosses the negative real axis: the real root
/// of z^3 + 4 z^2 + 12 z + 24 = 0 (|1 + z + z^2/2 + z^3/6 + z^4/24| = 1), i.e. h |lambda| <= 2.785.
inline constexpr double kRk4RealStabilityLimit = 2.785293563;

/// |d p_i' / d p_i| of a chamber of volume V fed by a fully open edge at zero pressure drop,
/// the stiffest point of the plant, 1/s: (beta / V) (5/4 K_e x_max / sqrt(dp_t) + C_ip + C_ep),
/// where 5/4 K_e x_max / sqrt(dp_t) is the laminar blend's slope at zero drop (valve.hpp).
[[nodiscard]] double laminar_pressure_rate_per_s(const PlantParameters& parameters,
                                                 double chamber_volume_m3) noexcept;

/// Largest |lambda| of the second-order spool x'' = w_n^2 (k_xv u - x) - 2 zeta w_n x', 1/s:
/// w_n (zeta + sqrt(zeta^2 - 1)) when overdamped (zeta >= 1: real poles, the faster one; 14 848
/// 1/s for w_n = 1500 rad/s, zeta = 5), w_n when underdamped (a complex pair of modulus w_n); 0
/// for the static valve. The spool's dynamics do not depend on the pressures or the piston
/// (no flow forces), so the plant's Jacobian is block-triangular and these are eigenvalues of
/// the whole plant, the same in every state. A spool velocity limit (valve::spool_rates) only
/// lowers this: while the velocity is held at the limit the spool block's Jacobian is
/// [[0, 0], [0, 0]] (x_v' = +-v_max, v_v' = 0), otherwise it is the linear second order's, so
/// the bound holds in every state with or without the limit.
[[nodiscard]] double spool_stiffness_per_s(const ValveParameters& valve) noexcept;

/// Largest h with h lambda inside classical RK4's stability region |1 + z + z^2/2 + z^3/6 +
/// z^4/24| <= 1, for an eigenvalue lambda with Re lambda < 0, s (bisection along the ray of
/// lambda to 1e-12 relative; on the negative real axis kRk4RealStabilityLimit / |lambda|).
/// Everywhere in the left half-plane the region reaches beyond |z| = 2.61 (its narrowest,
/// near 123 degrees), so h |lambda| <= 2.5 is stable for any such lambda: the simulator's
/// sub-step rule uses that bound.
[[nodiscard]] double rk4_max_step_s(double lambda_real_per_s, double lambda_imag_per_s) noexcept;

/// The magnitude below which h |lambda| keeps RK4 stable for every eigenvalue in the left
/// half-plane, with a margin (the region's narrowest radius is 2.6157): the adaptive sub-step
/// rule's bound (sim::SimulationSettings::adaptive_substeps).
inline constexpr double kRk4StableStepTimesStiffness = 2.5;

/// Capability figures of the parameter set (expects a valid set, see `validate`).
[[nodiscard]] PlantCapability assess_plant(const PlantParameters& parameters);

/// Flow the fully open valve delivers to the load at load pressure p_L when it drives in
/// `direction` (+1: supply to chamber 1, -1: supply to chamber 2), m^3/s:
///   Q_max = K_v u_max sqrt(p_s - p_r - direction p_L)   (load-flow form of eq. 1),
/// zero when the radicand is not positive (the load pressure stalls the actuator).
[[nodiscard]] double available_load_flow_m3_per_s(const PlantParameters& parameters,
                                                  double load_pressure_Pa,
                                                  double direction) noexcept;

/// Largest amplitude X of x = X sin(2 pi f t) the fully open valve can follow. Per unit
/// amplitude the motion needs the flow q(t) = A v + C_tp P(t) at the load pressure
/// P(t) = (m a + B v + k_s x)/A; at each phase the valve delivers it iff
///   X^2 q^2 <= K^2 (p_s - p_r - sgn(q) X P),  K = K_v u_max,
/// a quadratic in X solved in closed form; the answer is its minimum over the period (sampled
/// at 0.1 degree), also capped by the stall force |X P| <= p_s - p_r. Friction is left out.
[[nodiscard]] double max_sine_amplitude_m(const PlantParameters& parameters,
                                          double frequency_Hz) noexcept;

}  // namespace hydrosteer::model
