#pragma once
/// \file
/// Physical parameters of the deviation control mechanism (DCM): fluid, double-rod cylinder,
/// load and servo valve. SI units throughout; every field carries its unit in its name.
///
/// Defaults are Ji & Liu (2021) Table 1 where the paper gives a value, corrected where Table 1
/// is inconsistent, and documented engineering values (with their source) where the paper is
/// silent. docs/model.md lists every field with unit, default, bounds and source; it is generated
/// from the same tables (`hydrosteer params --markdown`).

#include <array>
#include <string>
#include <tuple>
#include <vector>

#include "hydrosteer/model/parameter_table.hpp"

namespace hydrosteer::model {

/// Hydraulic fluid and supply. Pressures are gauge pressures relative to the atmosphere.
struct FluidParameters {
  double supply_pressure_Pa = 15.0e6;
  double return_pressure_Pa = 0.0;
  double bulk_modulus_Pa = 7.0e8;
  double density_kg_per_m3 = 850.0;
  double cavitation_pressure_Pa = -0.09e6;
};

/// Double-rod cylinder (equal areas on both sides of the piston).
struct CylinderParameters {
  double piston_area_m2 = 3.6e-3;
  double total_volume_m3 = 0.62e-3;
  double stroke_m = 0.16;
  double internal_leakage_m3_per_s_Pa = 2.0e-13;
  double external_leakage_m3_per_s_Pa = 1.0e-14;
};

/// Moving mass, its damping, the load's elastic stiffness, friction and the end stops.
struct LoadParameters {
  double mass_kg = 100.0;
  double viscous_damping_N_s_per_m = 5652.0;
  double stiffness_N_per_m = 0.0;
  double coulomb_friction_N = 0.0;
  double static_friction_N = 0.0;
  double stribeck_velocity_m_per_s = 0.01;
  double friction_smoothing_velocity_m_per_s = 1.0e-3;
  double end_stop_stiffness_N_per_m = 2.0e8;
  double end_stop_damping_N_s_per_m = 1.4e5;
};

/// How the spool responds to the control voltage.
enum class ValveDynamics {
  kStatic,       ///< paper eq. (3): x_v = k_xv * u, no lag
  kSecondOrder,  ///< spool as a second-order lag with natural frequency and damping below
};

/// Critically centred four-way servo/proportional valve.
struct ValveParameters {
  double discharge_coefficient = 0.602;
  double area_gradient_m = 1.63e-3;
  double max_spool_travel_m = 7.49e-3;
  double max_control_voltage_V = 10.0;
  double laminar_transition_pressure_Pa = 1.0e5;
  double natural_frequency_rad_per_s = 150.0;
  double damping_ratio = 0.7;
  double spool_velocity_limit_m_per_s = 0.0;
  ValveDynamics dynamics = ValveDynamics::kStatic;
};

/// Everything the plant needs.
struct PlantParameters {
  FluidParameters fluid;
  CylinderParameters cylinder;
  LoadParameters load;
  ValveParameters valve;
};

}  // namespace hydrosteer::model

namespace hydrosteer {

template <>
struct Describe<model::FluidParameters> {
  using S = model::FluidParameters;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(supply_pressure_Pa, "Pa", {0.0, 100.0e6, true, false},
                       "Supply pressure p_s (Table 1)."),
      HYDROSTEER_FIELD(return_pressure_Pa, "Pa", {-0.1e6, 10.0e6},
                       "Tank (return) pressure; the paper takes it as zero."),
      HYDROSTEER_FIELD(bulk_modulus_Pa, "Pa", {1.0e7, 3.0e9},
                       "Effective bulk modulus beta_e (Table 1), including hose and air."),
      HYDROSTEER_FIELD(density_kg_per_m3, "kg/m^3", {500.0, 1500.0},
                       "Oil density rho; not in Table 1: ISO VG 46 mineral oil near 40 degC."),
      HYDROSTEER_FIELD(cavitation_pressure_Pa, "Pa", {-0.101325e6, 0.0, true, false},
                       "Lowest gauge pressure a chamber can reach (about 0.1 bar absolute: gas "
                       "release)."),
  };
};

template <>
struct Describe<model::CylinderParameters> {
  using S = model::CylinderParameters;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(piston_area_m2, "m^2", kPositive, "Effective piston area A_p (Table 1)."),
      HYDROSTEER_FIELD(total_volume_m3, "m^3", kPositive,
                       "Total oil volume V_t of both chambers, piston centred. Table 1 prints "
                       "0.62e-4, which with A_p gives a 17 mm stroke; 0.62e-3 (172 mm swept "
                       "length) is the consistent value."),
      HYDROSTEER_FIELD(stroke_m, "m", kPositive,
                       "Usable stroke; the piston moves in [-stroke/2, +stroke/2]. Not in Table "
                       "1: chosen below V_t/A_p = 0.172 m so each chamber keeps a dead volume "
                       "at its end stop."),
      HYDROSTEER_FIELD(internal_leakage_m3_per_s_Pa, "m^3/(s*Pa)", kNonNegative,
                       "Internal (cross-piston) leakage coefficient C_ip; not in the paper: "
                       "typical of servo cylinders with clearance seals (1e-13 to 1e-12)."),
      HYDROSTEER_FIELD(external_leakage_m3_per_s_Pa, "m^3/(s*Pa)", kNonNegative,
                       "External (rod seal) leakage coefficient C_ep per chamber; not in the "
                       "paper: small."),
  };
};

template <>
struct Describe<model::LoadParameters> {
  using S = model::LoadParameters;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(mass_kg, "kg", kPositive,
                       "Total moving mass m_p (Table 1): piston, rod and slider."),
      HYDROSTEER_FIELD(viscous_damping_N_s_per_m, "N*s/m", kNonNegative,
                       "Viscous damping B_p (Table 1 prints N*m*s/rad; it is a linear damping)."),
      HYDROSTEER_FIELD(stiffness_N_per_m, "N/m", kNonNegative,
                       "Equivalent elastic stiffness k_s of the drilling load (eq. 4); the test "
                       "rig has none."),
      HYDROSTEER_FIELD(coulomb_friction_N, "N", kNonNegative,
                       "Coulomb friction F_c of seals and guides; 0 disables friction (the paper "
                       "lumps it)."),
      HYDROSTEER_FIELD(static_friction_N, "N", kNonNegative,
                       "Breakaway (static) friction F_s of the Stribeck curve; must be >= "
                       "coulomb_friction_N."),
      HYDROSTEER_FIELD(stribeck_velocity_m_per_s, "m/s", kPositive,
                       "Stribeck velocity v_s: where friction falls from F_s towards F_c."),
      HYDROSTEER_FIELD(friction_smoothing_velocity_m_per_s, "m/s", kPositive,
                       "Velocity scale of the tanh that replaces sgn(v) in the friction law "
                       "(keeps the ODE Lipschitz)."),
      HYDROSTEER_FIELD(end_stop_stiffness_N_per_m, "N/m", kPositive,
                       "Contact stiffness of the end stops (steel on steel, compliant mounting)."),
      HYDROSTEER_FIELD(end_stop_damping_N_s_per_m, "N*s/m", kNonNegative,
                       "Contact damping of the end stops: about half critical for 100 kg."),
  };
};

template <>
struct Describe<model::ValveParameters> {
  using S = model::ValveParameters;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(discharge_coefficient, "1", {0.0, 1.0, true, false},
                       "Flow (discharge) coefficient C_d (Table 1)."),
      HYDROSTEER_FIELD(area_gradient_m, "m", kPositive,
                       "Area gradient w of the metering edges (Table 1)."),
      HYDROSTEER_FIELD(max_spool_travel_m, "m", kPositive,
                       "Spool travel at full command. Not in Table 1: chosen so the valve passes "
                       "its rated 40 L/min at 7 MPa total valve drop (DLHZO-TES-PS-040 class, "
                       "3.5 MPa per edge)."),
      HYDROSTEER_FIELD(max_control_voltage_V, "V", kPositive,
                       "Command voltage at full spool travel; the amplifier saturates beyond it."),
      HYDROSTEER_FIELD(laminar_transition_pressure_Pa, "Pa", kPositive,
                       "Below this edge pressure drop the orifice law turns smoothly laminar "
                       "(keeps the ODE Lipschitz at zero drop; see docs/model.md)."),
      HYDROSTEER_FIELD(natural_frequency_rad_per_s, "rad/s", kPositive,
                       "Spool natural frequency omega_sv (Table 1), used by the second-order "
                       "valve."),
      HYDROSTEER_FIELD(damping_ratio, "1", kPositive,
                       "Spool damping ratio of the second-order valve; not in the paper: typical "
                       "0.7."),
      HYDROSTEER_FIELD(spool_velocity_limit_m_per_s, "m/s", kNonNegative,
                       "Largest spool speed of the second-order valve (its pilot stage's flow "
                       "saturates): a sine of spool amplitude A at f Hz above 2 pi f A > limit "
                       "slews, so the response at 90 % input is lower than at 5 %. 0: no limit "
                       "(the paper's linear spool); needs dynamics = 'second_order'."),
      HYDROSTEER_FIELD(dynamics, {"static", "second_order"},
                       "Spool model: 'static' (paper eq. 3, x_v = k_xv u) or 'second_order' (lag "
                       "with natural_frequency_rad_per_s and damping_ratio)."),
  };
};

}  // namespace hydrosteer

namespace hydrosteer::model {

/// All violations of the tables and of the cross-field rules (empty: valid). The key of each
/// error is prefixed with its section, e.g. "cylinder.stroke_m".
[[nodiscard]] std::vector<FieldError> validate(const PlantParameters& parameters);

/// Throws `std::invalid_argument` listing every violation; used by constructors.
void require_valid(const PlantParameters& parameters);

/// "static" / "second_order".
[[nodiscard]] std::string_view to_string(ValveDynamics dynamics) noexcept;

}  // namespace hydrosteer::model
