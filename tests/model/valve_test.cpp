#include "hydrosteer/model/valve.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "hydrosteer/model/design_model.hpp"
#include "hydrosteer/model/plant.hpp"

namespace hydrosteer::model {
namespace {

TEST(Valve, EdgeFlowIsOddAndFollowsTheOrificeLawAboveTransition) {
  const double gain = 3.0e-7;
  const double transition = 1.0e5;
  for (double dp : {2.0e5, 1.0e6, 7.5e6}) {
    EXPECT_DOUBLE_EQ(valve::edge_flow(gain, dp, transition), gain * std::sqrt(dp));
    EXPECT_DOUBLE_EQ(valve::edge_flow(gain, -dp, transition), -gain * std::sqrt(dp));
  }
}

TEST(Valve, LaminarRegionMatchesValueAndSlopeAtTransition) {
  const double gain = 1.0;
  const double transition = 1.0e5;
  const double below = valve::edge_flow(gain, transition * (1.0 - 1e-9), transition);
  EXPECT_NEAR(below, std::sqrt(transition), 1e-6);
  const double d = 1e-3;
  const double slope_below = (valve::edge_flow(gain, transition - d, transition) -
                              valve::edge_flow(gain, transition - 2 * d, transition)) / d;
  const double slope_turbulent = 0.5 / std::sqrt(transition);
  EXPECT_NEAR(slope_below / slope_turbulent, 1.0, 1e-4);
  EXPECT_EQ(valve::edge_flow(gain, 0.0, transition), 0.0);
}

TEST(Valve, LaminarRegionIsMonotonicWithFiniteSlopeAtZeroDrop) {
  const double transition = 1.0e5;
  double previous = valve::edge_flow(1.0, -transition, transition);
  for (int i = -999; i <= 1000; ++i) {
    const double flow = valve::edge_flow(1.0, transition * i / 1000.0, transition);
    EXPECT_GT(flow, previous) << i;
    previous = flow;
  }
  // Slope at zero drop: 5/4 / sqrt(dp_t) (finite: the ODE stays Lipschitz).
  const double h = 1.0;
  const double slope = (valve::edge_flow(1.0, h, transition) - valve::edge_flow(1.0, -h, transition)) /
                       (2.0 * h);
  EXPECT_NEAR(slope * std::sqrt(transition), 1.25, 1e-9);
}

class PortFlows : public ::testing::Test {
 protected:
  PlantParameters p;
  double gain = valve::edge_flow_gain(p.valve, p.fluid);
  double dpt = p.valve.laminar_transition_pressure_Pa;
  double ps = p.fluid.supply_pressure_Pa;
};

TEST_F(PortFlows, PositiveSpoolFeedsChamberOneFromSupplyAndDrainsChamberTwo) {
  const double x = 2.0e-3, p1 = 9.0e6, p2 = 4.0e6;
  const auto f = valve::port_flows(x, p1, p2, gain, p.fluid, dpt);
  // P -> A: C_d w x sqrt(2 (p_s - p1) / rho); B -> T: C_d w x sqrt(2 p2 / rho).
  const double k = p.valve.discharge_coefficient * p.valve.area_gradient_m * x;
  EXPECT_NEAR(f.into_chamber1_m3_per_s, k * std::sqrt(2.0 * (ps - p1) / p.fluid.density_kg_per_m3), 1e-15);
  EXPECT_NEAR(f.out_of_chamber2_m3_per_s, k * std::sqrt(2.0 * p2 / p.fluid.density_kg_per_m3), 1e-15);
  EXPECT_GT(f.into_chamber1_m3_per_s, 0.0);
  EXPECT_GT(f.out_of_chamber2_m3_per_s, 0.0);
}

TEST_F(PortFlows, NegativeSpoolFeedsChamberTwoFromSupplyAndDrainsChamberOne) {
  const double x = -2.0e-3, p1 = 9.0e6, p2 = 4.0e6;
  const auto f = valve::port_flows(x, p1, p2, gain, p.fluid, dpt);
  const double k = p.valve.discharge_coefficient * p.valve.area_gradient_m * std::abs(x);
  // A -> T: chamber 1 loses flow; P -> B: chamber 2 gains (out_of_chamber2 < 0).
  EXPECT_NEAR(f.into_chamber1_m3_per_s, -k * std::sqrt(2.0 * p1 / p.fluid.density_kg_per_m3), 1e-15);
  EXPECT_NEAR(f.out_of_chamber2_m3_per_s, -k * std::sqrt(2.0 * (ps - p2) / p.fluid.density_kg_per_m3),
              1e-15);
}

TEST_F(PortFlows, SwappingChambersAndSpoolSignMirrorsTheFlows) {
  for (double x : {1.0e-4, 3.0e-3, 7.0e-3}) {
    for (auto [p1, p2] : {std::pair{9.0e6, 4.0e6}, std::pair{14.95e6, 0.02e6}, std::pair{2.0e6, 12.0e6}}) {
      const auto f = valve::port_flows(x, p1, p2, gain, p.fluid, dpt);
      const auto m = valve::port_flows(-x, p2, p1, gain, p.fluid, dpt);
      EXPECT_DOUBLE_EQ(m.into_chamber1_m3_per_s, -f.out_of_chamber2_m3_per_s);
      EXPECT_DOUBLE_EQ(m.out_of_chamber2_m3_per_s, -f.into_chamber1_m3_per_s);
    }
  }
}

TEST_F(PortFlows, ReverseDropsReverseTheEdgeFlows) {
  // Chamber 1 above supply with the P -> A edge open: flow goes back to supply.
  const auto f = valve::port_flows(2.0e-3, ps + 1.0e6, -0.05e6, gain, p.fluid, dpt);
  EXPECT_LT(f.into_chamber1_m3_per_s, 0.0);
  // Chamber 2 below tank with B -> T open: it sucks oil from the tank.
  EXPECT_LT(f.out_of_chamber2_m3_per_s, 0.0);
}

TEST_F(PortFlows, ZeroLapClosesEveryEdgeAtNull) {
  for (auto [p1, p2] : {std::pair{9.0e6, 4.0e6}, std::pair{0.0, 15.0e6}, std::pair{15.0e6, 0.0}}) {
    const auto f = valve::port_flows(0.0, p1, p2, gain, p.fluid, dpt);
    EXPECT_EQ(f.into_chamber1_m3_per_s, 0.0);
    EXPECT_EQ(f.out_of_chamber2_m3_per_s, 0.0);
  }
  // Critically centred: the flow is proportional to the opening right from zero (no overlap
  // dead band, no underlap leakage): halving a tiny opening halves the flow.
  const auto small = valve::port_flows(2.0e-6, 9.0e6, 4.0e6, gain, p.fluid, dpt);
  const auto half = valve::port_flows(1.0e-6, 9.0e6, 4.0e6, gain, p.fluid, dpt);
  EXPECT_NEAR(half.into_chamber1_m3_per_s / small.into_chamber1_m3_per_s, 0.5, 1e-12);
}

TEST_F(PortFlows, LoadFlowAtSymmetricPressuresIsTheLoadFlowLawWithoutAHalf) {
  // Paper eq. (1) prints Q_L = 1/2 C_d w x_v sqrt((p_s - sgn(x_v) p_L)/rho). With the per-edge
  // law and p_1 + p_2 = p_s the load flow (Q_1 + Q_2)/2 is C_d w x_v sqrt((p_s - sgn p_L)/rho):
  // no factor 1/2, and K_v (design model) is the same gain.
  const double kv = load_flow_gain(p);
  for (double u : {-8.0, -2.0, 3.0, 10.0}) {
    for (double pl : {-6.0e6, 0.0, 4.0e6}) {
      const double x = valve::spool_gain_m_per_V(p.valve) * u;
      const auto f = valve::port_flows(x, 0.5 * (ps + pl), 0.5 * (ps - pl), gain, p.fluid, dpt);
      const double load_flow = 0.5 * (f.into_chamber1_m3_per_s + f.out_of_chamber2_m3_per_s);
      const double sign = u > 0.0 ? 1.0 : -1.0;
      const double law = kv * u * std::sqrt(ps - sign * pl);
      EXPECT_NEAR(load_flow / law, 1.0, 1e-12) << u << " " << pl;
      EXPECT_DOUBLE_EQ(f.into_chamber1_m3_per_s, f.out_of_chamber2_m3_per_s);
    }
  }
}

TEST(ValveGain, RatedFlowOfTheDefaultValveIs40LitresPerMinuteAt7MPa) {
  const PlantParameters p;
  // 0.602 * 1.63e-3 m * 7.49e-3 m * sqrt(2 * 3.5e6 Pa / 850 kg/m^3) = 6.670e-4 m^3/s.
  const double q = valve::rated_flow_m3_per_s(p.valve, p.fluid, 7.0e6);
  EXPECT_NEAR(q * 60.0e3, 40.0, 0.05);
}

TEST(SpoolDynamics, SecondOrderSpoolSettlesAtGainTimesCommandAndSaturatesTheCommand) {
  PlantParameters p;
  p.valve.dynamics = ValveDynamics::kSecondOrder;
  EXPECT_EQ(valve::saturate_command(25.0, p.valve), 10.0);
  EXPECT_EQ(valve::saturate_command(-25.0, p.valve), -10.0);
  EXPECT_EQ(valve::saturate_command(std::nan(""), p.valve), 0.0);
  // At rest on target the spool acceleration is zero; off target it is w^2 (target - x).
  const double target = valve::spool_gain_m_per_V(p.valve) * 4.0;
  EXPECT_DOUBLE_EQ(valve::spool_acceleration(target, 0.0, 4.0, p.valve), 0.0);
  EXPECT_NEAR(valve::spool_acceleration(0.0, 0.0, 4.0, p.valve), 150.0 * 150.0 * target, 1e-9);
  EXPECT_NEAR(valve::spool_acceleration(0.0, 1.0, 0.0, p.valve), -2.0 * 0.7 * 150.0, 1e-12);
}

// The spool velocity limit (valve::spool_rates, constrain_spool): off (0) and below the limit
// the rates are the second order's bit for bit; at the limit the velocity is held there while
// the second order pushes outwards and released as soon as it pulls back.
TEST(SpoolDynamics, VelocityLimitHoldsTheSpoolAtItsSlewRateAndIsInertBelowIt) {
  PlantParameters p;
  p.valve.dynamics = ValveDynamics::kSecondOrder;
  const double x = 1.0e-3, far_command = 8.0;  // the target k_xv * 8 V = 6 mm is ahead
  for (const double v : {0.0, 0.1, -0.25}) {
    const valve::SpoolRates off = valve::spool_rates(x, v, far_command, p.valve);
    EXPECT_EQ(off.position_m_per_s, v);
    EXPECT_EQ(off.velocity_m_per_s2, valve::spool_acceleration(x, v, far_command, p.valve));
  }
  p.valve.spool_velocity_limit_m_per_s = 0.4;
  const valve::SpoolRates below = valve::spool_rates(x, 0.3, far_command, p.valve);
  EXPECT_EQ(below.position_m_per_s, 0.3);
  EXPECT_EQ(below.velocity_m_per_s2, valve::spool_acceleration(x, 0.3, far_command, p.valve));
  // At the limit, pushed further out: held (x_v' = v_max, v_v' = 0).
  ASSERT_GT(valve::spool_acceleration(x, 0.4, far_command, p.valve), 0.0);
  const valve::SpoolRates held = valve::spool_rates(x, 0.4, far_command, p.valve);
  EXPECT_EQ(held.position_m_per_s, 0.4);
  EXPECT_EQ(held.velocity_m_per_s2, 0.0);
  // Beyond it (an RK4 stage may overshoot): the position still moves at v_max.
  EXPECT_EQ(valve::spool_rates(x, 0.45, far_command, p.valve).position_m_per_s, 0.4);
  // At the limit with the target behind: the second order decelerates it.
  const valve::SpoolRates back = valve::spool_rates(x, 0.4, -8.0, p.valve);
  EXPECT_LT(back.velocity_m_per_s2, 0.0);
  EXPECT_EQ(back.velocity_m_per_s2, valve::spool_acceleration(x, 0.4, -8.0, p.valve));
  // The negative side mirrors it.
  EXPECT_EQ(valve::spool_rates(-x, -0.4, -far_command, p.valve).velocity_m_per_s2, 0.0);
  EXPECT_EQ(valve::spool_rates(-x, -0.5, -far_command, p.valve).position_m_per_s, -0.4);
  // After a step the velocity is within the limit and the position within the travel.
  double position = 8.0e-3, velocity = 0.9;
  valve::constrain_spool(position, velocity, p.valve);
  EXPECT_EQ(position, p.valve.max_spool_travel_m);
  EXPECT_EQ(velocity, 0.0);
  position = 1.0e-3;
  velocity = -0.9;
  valve::constrain_spool(position, velocity, p.valve);
  EXPECT_EQ(velocity, -0.4);
}

// A full-travel reversal of the limited spool takes at least 2 x_max / v_max: the slew.
TEST(SpoolDynamics, VelocityLimitedPlantSpoolSlewsAtTheLimit) {
  PlantParameters p;
  p.valve.dynamics = ValveDynamics::kSecondOrder;
  p.valve.spool_velocity_limit_m_per_s = 0.4;
  const Plant plant(p);
  PlantState s = plant.rest_state();
  PlantInput input;
  input.valve_command_V = 10.0;
  const double h = 1.0e-5;
  double fastest = 0.0;
  for (int k = 0; k < 8000; ++k) {  // 80 ms of explicit Euler on the spool's block
    const PlantState r = plant.derivative(s, input);
    s.spool_position() += h * r.spool_position();
    s.spool_velocity() += h * r.spool_velocity();
    plant.constrain(s, input);
    fastest = std::max(fastest, std::abs(r.spool_position()));
  }
  EXPECT_EQ(fastest, 0.4);
  EXPECT_NEAR(s.spool_position(), p.valve.max_spool_travel_m, 1e-4);
  EXPECT_TRUE(validate(p).empty());
  p.valve.dynamics = ValveDynamics::kStatic;
  const auto errors = validate(p);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors.front().key, "valve.spool_velocity_limit_m_per_s");
}

}  // namespace
}  // namespace hydrosteer::model
