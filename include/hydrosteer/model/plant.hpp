#pragma once
/// \file
/// The full nonlinear plant: servo valve -> two cylinder chambers -> load (paper eqs. 1-6).
///
/// `Plant` is immutable after construction (Drake's "the model is const"): it holds validated
/// parameters and constants derived from them once. All changing data lives in `PlantState`.
/// `derivative()` is a pure function of (state, input) and allocates, throws and prints nothing.

#include "hydrosteer/model/cylinder.hpp"
#include "hydrosteer/model/load.hpp"
#include "hydrosteer/model/parameters.hpp"
#include "hydrosteer/model/plant_state.hpp"
#include "hydrosteer/model/valve.hpp"

namespace hydrosteer::model {

class Plant {
 public:
  /// Validates `parameters` (throws std::invalid_argument listing every violation).
  explicit Plant(const PlantParameters& parameters);

  [[nodiscard]] const PlantParameters& parameters() const noexcept { return parameters_; }

  /// d(state)/dt for the held input. With the static valve the spool entries of the result are
  /// zero: the spool follows the command algebraically (see `constrain`).
  [[nodiscard]] PlantState derivative(const PlantState& state,
                                      const PlantInput& input) const noexcept;

  /// Projects a state onto the admissible set after an integration step: pressures not below the
  /// cavitation bound; spool within its travel (static valve: spool = k_xv * saturated command).
  void constrain(PlantState& state, const PlantInput& input) const noexcept;

  /// Spool position actually metering the flow for this state and input, m.
  [[nodiscard]] double metering_spool_position(const PlantState& state,
                                               const PlantInput& input) const noexcept;

  /// Piston acceleration for this state and input, m/s^2 (the second entry of `derivative`).
  [[nodiscard]] double acceleration(const PlantState& state, const PlantInput& input) const noexcept;

  /// Largest |d p_i' / d p_i| of the two chambers at this state and input, 1/s:
  /// (beta / V_i) (slope of the open edge at its present drop + C_ip + C_ep). The pressure
  /// dynamics are the stiffest part of the plant (docs/model.md, "Integration step"): RK4 with
  /// step h is stable for them while h times this stays below model::kRk4RealStabilityLimit
  /// (2.785), so a simulator can choose its sub-step count from it.
  [[nodiscard]] double pressure_stiffness_per_s(const PlantState& state,
                                                const PlantInput& input) const noexcept;

  /// Upper bound of `pressure_stiffness_per_s` over all chamber pressures for this piston
  /// position and spool opening: the open edges at zero drop (their laminar slope is the
  /// largest), 1/s. Unlike the value at the state it cannot be exceeded later in a control period
  /// unless the piston or the spool moves, so `ceil(T_c * bound / 2.5)` sub-steps keep RK4
  /// stable over the whole period (docs/model.md, "Known limits": adaptive sub-steps).
  [[nodiscard]] double pressure_stiffness_bound_per_s(const PlantState& state,
                                                      const PlantInput& input) const noexcept;

  /// Rest state at `position_m` with both chambers at half the supply pressure above return
  /// (the null-load pressure of a symmetric, critically centred valve).
  [[nodiscard]] PlantState rest_state(double position_m = 0.0) const noexcept;

  /// Edge flow gain C_d w sqrt(2/rho), m^2/s/sqrt(Pa) per metre of opening (derived once).
  [[nodiscard]] double edge_flow_gain() const noexcept { return edge_gain_; }

 private:
  PlantParameters parameters_;
  double edge_gain_;
  double spool_gain_m_per_V_;
};

// The derivative and what it calls are inline: the RK4 loop (Simulator::advance_plant) calls
// them four times per sub-step, and inlined they cost no call and no state round trip
// through memory (bench/README.md, "Campaigns"). Same operations in the same order: the
// results are those of the out-of-line versions.

inline double Plant::metering_spool_position(const PlantState& state,
                                             const PlantInput& input) const noexcept {
  const auto& v = parameters_.valve;
  if (v.dynamics == ValveDynamics::kStatic) {
    return spool_gain_m_per_V_ * valve::saturate_command(input.valve_command_V, v);
  }
  const double x = state.spool_position();
  const double limit = v.max_spool_travel_m;
  return x > limit ? limit : (x < -limit ? -limit : x);
}

inline double Plant::acceleration(const PlantState& state, const PlantInput& input) const noexcept {
  const auto& p = parameters_;
  return load::acceleration_m_per_s2(state.position(), state.velocity(), state.load_pressure(),
                                     p.cylinder.piston_area_m2, input.external_force_N, p.load,
                                     p.cylinder.stroke_m);
}

inline PlantState Plant::derivative(const PlantState& state, const PlantInput& input) const noexcept {
  const auto& p = parameters_;
  PlantState rate;

  // Valve (eqs. 1-3 per metering edge).
  const double spool = metering_spool_position(state, input);
  const valve::PortFlows flows =
      valve::port_flows(spool, state.pressure1(), state.pressure2(), edge_gain_, p.fluid,
                        p.valve.laminar_transition_pressure_Pa);

  // Chambers (eqs. 5-6, corrected external leakage of chamber 2).
  const cylinder::ChamberVolumes volumes = cylinder::chamber_volumes(state.position(), p.cylinder);
  const cylinder::PressureRates pressure =
      cylinder::pressure_rates(state.velocity(), state.pressure1(), state.pressure2(), volumes,
                               flows.into_chamber1_m3_per_s, flows.out_of_chamber2_m3_per_s,
                               p.cylinder, p.fluid.bulk_modulus_Pa);

  // Load (eq. 4).
  rate.position() = state.velocity();
  rate.velocity() = acceleration(state, input);
  rate.pressure1() = cylinder::bounded_pressure_rate(state.pressure1(), pressure.chamber1_Pa_per_s,
                                                     p.fluid.cavitation_pressure_Pa);
  rate.pressure2() = cylinder::bounded_pressure_rate(state.pressure2(), pressure.chamber2_Pa_per_s,
                                                     p.fluid.cavitation_pressure_Pa);

  // Spool (second order with its velocity limit, valve::spool_rates).
  if (p.valve.dynamics == ValveDynamics::kSecondOrder) {
    const double command = valve::saturate_command(input.valve_command_V, p.valve);
    const valve::SpoolRates spool_rate =
        valve::spool_rates(state.spool_position(), state.spool_velocity(), command, p.valve);
    rate.spool_position() = spool_rate.position_m_per_s;
    rate.spool_velocity() = spool_rate.velocity_m_per_s2;
  }
  return rate;
}

}  // namespace hydrosteer::model
