#pragma once
/// \file
/// The full nonlinear plant: servo valve -> two cylinder chambers -> load (paper eqs. 1-6).
///
/// `Plant` is immutable after construction (Drake's "the model is const"): it holds validated
/// parameters and constants derived from them once. All changing data lives in `PlantState`.
/// `derivative()` is a pure function of (state, input) and allocates, throws and prints nothing.

#include "hydrosteer/model/parameters.hpp"
#include "hydrosteer/model/plant_state.hpp"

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

}  // namespace hydrosteer::model
