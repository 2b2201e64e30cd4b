#include "hydrosteer/model/plant.hpp"

#include "hydrosteer/model/cylinder.hpp"
#include "hydrosteer/model/load.hpp"
#include "hydrosteer/model/valve.hpp"

namespace hydrosteer::model {

Plant::Plant(const PlantParameters& parameters)
    : parameters_(parameters),
      edge_gain_(valve::edge_flow_gain(parameters.valve, parameters.fluid)),
      spool_gain_m_per_V_(valve::spool_gain_m_per_V(parameters.valve)) {
  require_valid(parameters_);
}

void Plant::constrain(PlantState& state, const PlantInput& input) const noexcept {
  const auto& p = parameters_;
  const double lowest = p.fluid.cavitation_pressure_Pa;
  if (state.pressure1() < lowest) state.pressure1() = lowest;
  if (state.pressure2() < lowest) state.pressure2() = lowest;

  if (p.valve.dynamics == ValveDynamics::kStatic) {
    state.spool_position() = metering_spool_position(state, input);
    state.spool_velocity() = 0.0;
    return;
  }
  valve::constrain_spool(state.spool_position(), state.spool_velocity(), p.valve);
}

double Plant::pressure_stiffness_per_s(const PlantState& state,
                                       const PlantInput& input) const noexcept {
  const auto& p = parameters_;
  const double spool = metering_spool_position(state, input);
  const double conductance = edge_gain_ * std::abs(spool);
  const double transition = p.valve.laminar_transition_pressure_Pa;
  const double ps = p.fluid.supply_pressure_Pa;
  const double pr = p.fluid.return_pressure_Pa;
  // The edge open to each chamber: P->A and B->T for spool >= 0, A->T and P->B otherwise.
  const double drop1 = spool >= 0.0 ? ps - state.pressure1() : state.pressure1() - pr;
  const double drop2 = spool >= 0.0 ? state.pressure2() - pr : ps - state.pressure2();
  const double leakage =
      p.cylinder.internal_leakage_m3_per_s_Pa + p.cylinder.external_leakage_m3_per_s_Pa;
  const cylinder::ChamberVolumes volumes = cylinder::chamber_volumes(state.position(), p.cylinder);
  const double beta = p.fluid.bulk_modulus_Pa;
  const double rate1 =
      beta / volumes.chamber1_m3 * (valve::edge_flow_slope(conductance, drop1, transition) + leakage);
  const double rate2 =
      beta / volumes.chamber2_m3 * (valve::edge_flow_slope(conductance, drop2, transition) + leakage);
  return rate1 > rate2 ? rate1 : rate2;
}

double Plant::pressure_stiffness_bound_per_s(const PlantState& state,
                                             const PlantInput& input) const noexcept {
  const auto& p = parameters_;
  const double conductance = edge_gain_ * std::abs(metering_spool_position(state, input));
  const double slope = valve::edge_flow_slope(conductance, 0.0, p.valve.laminar_transition_pressure_Pa);
  const double leakage =
      p.cylinder.internal_leakage_m3_per_s_Pa + p.cylinder.external_leakage_m3_per_s_Pa;
  const cylinder::ChamberVolumes volumes = cylinder::chamber_volumes(state.position(), p.cylinder);
  const double smallest = volumes.chamber1_m3 < volumes.chamber2_m3 ? volumes.chamber1_m3
                                                                    : volumes.chamber2_m3;
  return p.fluid.bulk_modulus_Pa / smallest * (slope + leakage);
}

PlantState Plant::rest_state(double position_m) const noexcept {
  PlantState state;
  const double mid = 0.5 * (parameters_.fluid.supply_pressure_Pa +
                            parameters_.fluid.return_pressure_Pa);
  state.position() = position_m;
  state.pressure1() = mid;
  state.pressure2() = mid;
  return state;
}

}  // namespace hydrosteer::model
