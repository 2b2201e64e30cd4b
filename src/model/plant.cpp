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

double Plant::metering_spool_position(const PlantState& state,
                                      const PlantInput& input) const noexcept {
  const auto& v = parameters_.valve;
  if (v.dynamics == ValveDynamics::kStatic) {
    return spool_gain_m_per_V_ * valve::saturate_command(input.valve_command_V, v);
  }
  const double x = state.spool_position();
  const double limit = v.max_spool_travel_m;
  return x > limit ? limit : (x < -limit ? -limit : x);
}

double Plant::acceleration(const PlantState& state, const PlantInput& input) const noexcept {
  const auto& p = parameters_;
  return load::acceleration_m_per_s2(state.position(), state.velocity(), state.load_pressure(),
                                     p.cylinder.piston_area_m2, input.external_force_N, p.load,
                                     p.cylinder.stroke_m);
}

PlantState Plant::derivative(const PlantState& state, const PlantInput& input) const noexcept {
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

  // Spool.
  if (p.valve.dynamics == ValveDynamics::kSecondOrder) {
    const double command = valve::saturate_command(input.valve_command_V, p.valve);
    rate.spool_position() = state.spool_velocity();
    rate.spool_velocity() =
        valve::spool_acceleration(state.spool_position(), state.spool_velocity(), command, p.valve);
  }
  return rate;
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
  // The spool hits its mechanical stop: it stays there and stops moving outwards.
  const double limit = p.valve.max_spool_travel_m;
  if (state.spool_position() > limit) {
    state.spool_position() = limit;
    if (state.spool_velocity() > 0.0) state.spool_velocity() = 0.0;
  } else if (state.spool_position() < -limit) {
    state.spool_position() = -limit;
    if (state.spool_velocity() < 0.0) state.spool_velocity() = 0.0;
  }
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
