#pragma once
/// \file
/// Load dynamics: force balance of the piston, rod and slider (paper eq. 4) with optional
/// Stribeck friction and end stops.
///   m a = p_L A - B v - k_s x - F_L - F_friction(v) - F_stop(x, v)

#include <cmath>

#include "hydrosteer/model/parameters.hpp"

namespace hydrosteer::model::load {

/// Stribeck friction force opposing motion, N (0 when coulomb and static friction are 0):
///   F_f = (F_c + (F_s - F_c) exp(-(v/v_s)^2)) tanh(v / v_tanh).
/// The tanh replaces sgn(v) so the force is Lipschitz in v.
[[nodiscard]] inline double friction_force_N(double velocity_m_per_s,
                                             const LoadParameters& load) noexcept {
  if (load.coulomb_friction_N == 0.0 && load.static_friction_N == 0.0) return 0.0;
  const double ratio = velocity_m_per_s / load.stribeck_velocity_m_per_s;
  const double level = load.coulomb_friction_N +
                       (load.static_friction_N - load.coulomb_friction_N) * std::exp(-ratio * ratio);
  return level * std::tanh(velocity_m_per_s / load.friction_smoothing_velocity_m_per_s);
}

/// End-stop contact force pushing the piston back into [-stroke/2, stroke/2], N.
/// Spring-damper contact that only pushes (never pulls the piston onto the stop).
[[nodiscard]] inline double end_stop_force_N(double position_m, double velocity_m_per_s,
                                             const LoadParameters& load,
                                             double stroke_m) noexcept {
  const double limit = 0.5 * stroke_m;
  double penetration = 0.0;
  if (position_m > limit) {
    penetration = position_m - limit;
  } else if (position_m < -limit) {
    penetration = position_m + limit;
  } else {
    return 0.0;
  }
  const double force = load.end_stop_stiffness_N_per_m * penetration +
                       load.end_stop_damping_N_s_per_m * velocity_m_per_s;
  // Positive penetration: the stop pushes in the negative direction, and vice versa.
  if (penetration > 0.0) return force > 0.0 ? force : 0.0;
  return force < 0.0 ? force : 0.0;
}

/// Piston acceleration from the force balance, m/s^2 (eq. 4 plus friction and stops).
[[nodiscard]] inline double acceleration_m_per_s2(double position_m, double velocity_m_per_s,
                                                  double load_pressure_Pa, double area_m2,
                                                  double external_force_N,
                                                  const LoadParameters& load,
                                                  double stroke_m) noexcept {
  const double hydraulic = load_pressure_Pa * area_m2;
  const double resisting = load.viscous_damping_N_s_per_m * velocity_m_per_s +
                           load.stiffness_N_per_m * position_m + external_force_N +
                           friction_force_N(velocity_m_per_s, load) +
                           end_stop_force_N(position_m, velocity_m_per_s, load, stroke_m);
  return (hydraulic - resisting) / load.mass_kg;
}

}  // namespace hydrosteer::model::load
