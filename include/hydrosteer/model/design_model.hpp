#pragma once
/// \file
/// The third-order design model that model-based controllers use (paper eqs. 7-9), derived
/// from the full plant's parameters. docs/model.md derives it; the corrections of the paper are:
///   theta_2 = -(k_s/m + 4 beta (C_tp B + A^2)/(m V_t))     (paper prints +)
///   theta_3 = -(B/m + 4 beta C_tp / V_t)                   (paper prints +)
///   g       = 4 beta A K_v / (m V_t) * sqrt(p_s - sgn(u) p_L), K_v = C_d w k_xv / sqrt(rho)
///   d       = -4 beta C_tp F_L / (m V_t) - F_L' / m       (first derivative of F_L)
/// with x = [x_p, v_p, a_p] and x3' = theta1 x1 + theta2 x2 + theta3 x3 + g u + d.

#include <cmath>

#include "hydrosteer/model/parameters.hpp"

namespace hydrosteer::model {

/// Load-flow valve gain K_v = C_d w k_xv / sqrt(rho), m^3/(s*V*sqrt(Pa)):
/// Q_L = K_v u sqrt(p_s - sgn(u) p_L) for a symmetric valve with return pressure 0.
[[nodiscard]] double load_flow_gain(const PlantParameters& p) noexcept;

/// Total leakage coefficient C_tp = C_ip + C_ep/2, m^3/(s*Pa) (eq. 7).
[[nodiscard]] double total_leakage(const CylinderParameters& c) noexcept;

/// Coefficients of the third-order model (eq. 8), computed once from parameters.
struct DesignModel {
  double theta1_per_s3 = 0.0;  ///< coefficient of x1 in x3', 1/s^3
  double theta2_per_s2 = 0.0;  ///< coefficient of x2 in x3', 1/s^2
  double theta3_per_s = 0.0;   ///< coefficient of x3 in x3', 1/s
  /// g(x) / sqrt(p_s - sgn(u) p_L) = 4 beta A K_v/(m V_t), m/(s^3 V sqrt(Pa)).
  double input_gain_coefficient = 0.0;
  double supply_pressure_Pa = 0.0;
  /// Coefficient of F_L in d: -4 beta C_tp/(m V_t), 1/(kg s) ... times N gives m/s^3.
  double force_coefficient_per_kg_s = 0.0;
  double inverse_mass_per_kg = 0.0;  ///< 1/m, multiplies -F_L' in d

  [[nodiscard]] static DesignModel from(const PlantParameters& p) noexcept;

  /// f(x) = theta1 x1 + theta2 x2 + theta3 x3, m/s^3.
  [[nodiscard]] double drift(double x1, double x2, double x3) const noexcept {
    return theta1_per_s3 * x1 + theta2_per_s2 * x2 + theta3_per_s * x3;
  }

  /// g(x) for the sign of `u` and the load pressure, m/(s^3 V). The radicand is kept >= 0.
  [[nodiscard]] double input_gain(double u, double load_pressure_Pa) const noexcept {
    const double sign = u > 0.0 ? 1.0 : (u < 0.0 ? -1.0 : 0.0);
    const double radicand = supply_pressure_Pa - sign * load_pressure_Pa;
    return input_gain_coefficient * std::sqrt(radicand > 0.0 ? radicand : 0.0);
  }

  /// g0 as a controller uses it: the radicand floored at `min_radicand_fraction * p_s`, so 1/g0
  /// stays bounded when the measured load pressure nears the supply pressure.
  [[nodiscard]] double input_gain_floored(double sign_u, double load_pressure_Pa,
                                          double min_radicand_fraction) const noexcept {
    const double radicand = supply_pressure_Pa - sign_u * load_pressure_Pa;
    const double floor = min_radicand_fraction * supply_pressure_Pa;
    return input_gain_coefficient * std::sqrt(radicand > floor ? radicand : floor);
  }

  /// Input gain with the radicand at p_s (sgn(u) p_L = 0): the nominal g_0 at zero load.
  [[nodiscard]] double nominal_input_gain() const noexcept {
    return input_gain_coefficient * std::sqrt(supply_pressure_Pa);
  }

  /// d = -4 beta C_tp F_L/(m V_t) - F_L'/m, m/s^3.
  [[nodiscard]] double disturbance(double force_N, double force_rate_N_per_s) const noexcept {
    return force_coefficient_per_kg_s * force_N - inverse_mass_per_kg * force_rate_N_per_s;
  }

  /// x3' = f(x) + g(x) u + d (eq. 8), m/s^3.
  [[nodiscard]] double jerk(double x1, double x2, double x3, double u, double load_pressure_Pa,
                            double force_N, double force_rate_N_per_s) const noexcept {
    return drift(x1, x2, x3) + input_gain(u, load_pressure_Pa) * u +
           disturbance(force_N, force_rate_N_per_s);
  }
};

}  // namespace hydrosteer::model
