// Open-loop physics of the full plant (paper eqs. 1-6): steady velocity against the orifice law,
// hydraulic natural frequency, end stops and pressure bounds, spool dynamics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "hydrosteer/model/cylinder.hpp"
#include "hydrosteer/model/design_model.hpp"
#include "hydrosteer/model/feasibility.hpp"
#include "hydrosteer/model/load.hpp"
#include "hydrosteer/model/plant.hpp"
#include "hydrosteer/model/valve.hpp"
#include "hydrosteer/sim/integrators.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::model {
namespace {

/// Integrates the plant with RK4 at step h for `steps` steps under a constant input,
/// projecting after each step as the simulator does.
template <class Visit>
PlantState integrate(const Plant& plant, PlantState x, const PlantInput& input, double h,
                     int steps, Visit visit) {
  const auto rate = [&](double, const PlantState& s) { return plant.derivative(s, input); };
  plant.constrain(x, input);
  for (int i = 0; i < steps; ++i) {
    x = sim::rk4_step(rate, static_cast<double>(i) * h, x, h);
    plant.constrain(x, input);
    visit(static_cast<double>(i + 1) * h, x);
  }
  return x;
}

/// Steady velocity from the load-flow law (eq. 1 without 1/2, eq. 7 in steady state, eq. 4
/// with a = 0): A v + C_tp p_L = K_v u sqrt(p_s - sgn(u) p_L), p_L = (B v + F)/A. Solved by
/// bisection (the left side rises and the right side falls with v).
double analytic_steady_velocity(const PlantParameters& p, double u, double force) {
  const double area = p.cylinder.piston_area_m2;
  const double kv = load_flow_gain(p);
  const double ctp = total_leakage(p.cylinder);
  const double sign = u > 0.0 ? 1.0 : -1.0;
  const auto residual = [&](double v) {
    const double pl = (p.load.viscous_damping_N_s_per_m * v + force) / area;
    return area * v + ctp * pl - kv * u * std::sqrt(p.fluid.supply_pressure_Pa - sign * pl);
  };
  double lo = -1.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (residual(mid) > 0.0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

struct SteadyCase {
  double voltage_V;
  double force_N;
  double internal_leakage;
};

class SteadyVelocity : public ::testing::TestWithParam<SteadyCase> {};

TEST_P(SteadyVelocity, MatchesTheOrificeLawWithLoadPressureAndLeakage) {
  const SteadyCase c = GetParam();
  PlantParameters p;
  p.cylinder.external_leakage_m3_per_s_Pa = 0.0;  // keeps p1 + p2 = p_s exactly (see below)
  p.cylinder.internal_leakage_m3_per_s_Pa = c.internal_leakage;
  const Plant plant(p);
  // Start at rest 70 mm behind the centre, so the piston stays clear of the stops for the
  // 0.5 s run. The slowest mode, the mean pressure (p_1 + p_2)/2 settling through the valve
  // conductance, has a time constant of about 25 ms at 3 V: 0.5 s is 20 of them.
  const double start = c.voltage_V > 0.0 ? -0.07 : 0.07;
  PlantState x = plant.rest_state(start);
  double max_late_acceleration = 0.0;
  x = integrate(plant, x, PlantInput{c.voltage_V, c.force_N}, 2.0e-5, 25000,
                [&](double t, const PlantState& s) {
                  if (t > 0.4) {
                    max_late_acceleration = std::max(
                        max_late_acceleration,
                        std::abs(plant.acceleration(s, PlantInput{c.voltage_V, c.force_N})));
                  }
                });
  ASSERT_LT(std::abs(x.position()), 0.5 * p.cylinder.stroke_m);
  EXPECT_LT(max_late_acceleration, 1.0e-3);  // steady: the transient has died out
  const double v = analytic_steady_velocity(p, c.voltage_V, c.force_N);
  std::printf("steady velocity at %g V, %g N: simulated %.9f m/s, load-flow law %.9f m/s\n",
              c.voltage_V, c.force_N, x.velocity(), v);
  // Without external leakage Q_1 = Q_2 in steady state, so p_s - p_1 = p_2 and the load-flow
  // law is exact (a = 0 and p' = 0 remove the chamber volumes): agreement to integration
  // accuracy. With the paper's factor 1/2 in eq. (1) the speed would be about half.
  EXPECT_NEAR(x.velocity() / v, 1.0, 1.0e-6) << "simulated " << x.velocity() << " analytic " << v;
  EXPECT_NEAR(x.pressure1() + x.pressure2(), p.fluid.supply_pressure_Pa, 1.0);
}

INSTANTIATE_TEST_SUITE_P(
    Plant, SteadyVelocity,
    ::testing::Values(SteadyCase{5.0, 0.0, 2.0e-13},        // no external force
                      SteadyCase{5.0, 20.0e3, 2.0e-13},     // 20 kN opposing: p_L = 5.6 MPa
                      SteadyCase{-7.0, 15.0e3, 2.0e-13},    // retracting, assisted by the force
                      SteadyCase{3.0, -10.0e3, 2.0e-11}));  // large leakage: 6 % of the flow

TEST(SteadyVelocity, ExternalLeakageShiftsTheMeanPressureButKeepsTheLoadFlowLaw) {
  // With C_ep > 0 chamber 1 loses C_ep p_1 and chamber 2 gains nothing from its seal, so
  // p_1 + p_2 drops below p_s; the load-flow law with C_tp = C_ip + C_ep/2 still holds to
  // first order in C_ep.
  PlantParameters p;
  p.cylinder.external_leakage_m3_per_s_Pa = 2.0e-12;
  const Plant plant(p);
  PlantState x = integrate(plant, plant.rest_state(-0.07), PlantInput{5.0, 10.0e3}, 2.0e-5, 25000,
                           [](double, const PlantState&) {});
  const double v = analytic_steady_velocity(p, 5.0, 10.0e3);
  PlantParameters no_external = p;
  no_external.cylinder.external_leakage_m3_per_s_Pa = 0.0;
  const double v_without = analytic_steady_velocity(no_external, 5.0, 10.0e3);
  // The external leakage slows the piston by |v_without / v - 1| = 0.6 %; the load-flow law
  // with C_tp = C_ip + C_ep/2 predicts that to within a tenth of the effect (measured 0.05 %:
  // second order in the leakage share of the flow).
  EXPECT_LT(std::abs(x.velocity() / v - 1.0), 0.15 * std::abs(v_without / v - 1.0));
  EXPECT_LT(x.pressure1() + x.pressure2(), p.fluid.supply_pressure_Pa);
}

/// Zero crossings of the velocity (linear interpolation) -> mean period.
double measured_period(const std::vector<double>& t, const std::vector<double>& v) {
  std::vector<double> crossings;
  for (std::size_t i = 1; i < v.size(); ++i) {
    if ((v[i - 1] < 0.0) != (v[i] < 0.0)) {
      crossings.push_back(t[i - 1] + (t[i] - t[i - 1]) * v[i - 1] / (v[i - 1] - v[i]));
    }
  }
  if (crossings.size() < 3) return 0.0;
  // Two zero crossings per period.
  return 2.0 * (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
}

struct FrequencyCase {
  double mass_kg;
  double total_volume_m3;
  double damping;
  double position_m;
};

class NaturalFrequency : public ::testing::TestWithParam<FrequencyCase> {};

TEST_P(NaturalFrequency, SmallSignalOscillationMatchesTheHydraulicSpring) {
  const FrequencyCase c = GetParam();
  PlantParameters p;
  p.load.mass_kg = c.mass_kg;
  p.cylinder.total_volume_m3 = c.total_volume_m3;
  p.load.viscous_damping_N_s_per_m = c.damping;
  const Plant plant(p);
  // Valve closed (critically centred, u = 0): both chambers are sealed and act as springs.
  // A 1 mm/s velocity kick (a force impulse of 0.1 N s on 100 kg).
  PlantState x = plant.rest_state(c.position_m);
  x.velocity() = 1.0e-3;
  std::vector<double> t, v;
  integrate(plant, x, PlantInput{0.0, 0.0}, 2.0e-6, 50000, [&](double time, const PlantState& s) {
    t.push_back(time);
    v.push_back(s.velocity());
  });
  const double measured = 2.0 * std::numbers::pi / measured_period(t, v);
  // Centred: omega_h = sqrt(4 beta A^2 / (V_t m)); off centre the two chambers are springs
  // beta A^2 / V_i in parallel. Damped by zeta: omega_d = omega_h sqrt(1 - zeta^2).
  const double area = p.cylinder.piston_area_m2;
  const auto volumes = cylinder::chamber_volumes(c.position_m, p.cylinder);
  const double stiffness =
      p.fluid.bulk_modulus_Pa * area * area * (1.0 / volumes.chamber1_m3 + 1.0 / volumes.chamber2_m3);
  const double predicted = std::sqrt(stiffness / p.load.mass_kg);
  std::printf("natural frequency (m %g kg, V_t %g m^3, B %g N s/m, x %g m): measured %.3f rad/s, "
              "spring formula %.3f rad/s\n",
              c.mass_kg, c.total_volume_m3, c.damping, c.position_m, measured, predicted);
  EXPECT_NEAR(measured / predicted, 1.0, 0.03);
  // The check is much tighter than the 3 % the issue asks for: it is the linear spring.
  EXPECT_NEAR(measured / predicted, 1.0, 2.0e-3) << "measured " << measured << " rad/s";
  if (c.position_m == 0.0) {
    const double formula = std::sqrt(4.0 * p.fluid.bulk_modulus_Pa * area * area /
                                     (p.cylinder.total_volume_m3 * p.load.mass_kg));
    EXPECT_NEAR(measured / formula, 1.0, 0.03);
    EXPECT_NEAR(assess_plant(p).hydraulic_natural_frequency_rad_per_s / formula, 1.0, 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(Plant, NaturalFrequency,
                         ::testing::Values(FrequencyCase{100.0, 0.62e-3, 0.0, 0.0},
                                           FrequencyCase{100.0, 0.62e-3, 5652.0, 0.0},
                                           FrequencyCase{120.0, 0.62e-3, 0.0, 0.0},
                                           FrequencyCase{100.0, 1.2e-3, 0.0, 0.0},
                                           FrequencyCase{100.0, 0.62e-3, 0.0, 0.05}));

TEST(NaturalFrequency, LogarithmicDecrementMatchesTheLinearisedDampingRatio) {
  PlantParameters p;  // Table 1 damping B = 5652 N s/m
  p.cylinder.internal_leakage_m3_per_s_Pa = 2.0e-12;  // make the leakage share visible (15 %)
  const Plant plant(p);
  PlantState x = plant.rest_state(0.0);
  x.velocity() = 1.0e-3;
  std::vector<double> peaks;
  double previous = 0.0, before = 0.0;
  integrate(plant, x, PlantInput{0.0, 0.0}, 2.0e-6, 50000, [&](double, const PlantState& s) {
    // Local maxima of the velocity.
    if (previous > before && previous > s.velocity() && previous > 0.0) peaks.push_back(previous);
    before = previous;
    previous = s.velocity();
  });
  ASSERT_GE(peaks.size(), 6u);
  const double n = static_cast<double>(peaks.size() - 1);
  const double decrement = std::log(peaks.front() / peaks.back()) / n;
  const double zeta = decrement / std::sqrt(4.0 * std::numbers::pi * std::numbers::pi + decrement * decrement);
  std::printf("damping ratio: log decrement %.5f, linearised %.5f\n", zeta,
              assess_plant(p).hydraulic_damping_ratio);
  // Leakage adds a slow real pole; the oscillatory pair's damping is what assess_plant reports.
  EXPECT_NEAR(zeta / assess_plant(p).hydraulic_damping_ratio, 1.0, 0.03) << "measured zeta " << zeta;
}

TEST(EndStops, SaturatingInputKeepsPistonInsideStrokeAndPressuresPhysical) {
  const PlantParameters p;
  const Plant plant(p);
  sim::SensorParameters sensors;
  sensors.ideal = true;
  const sim::SimulationSettings settings;  // the default plant step
  sim::Simulator simulator(plant, sim::SineReference{}, sim::Disturbance{}, sensors,
                           sim::ActuatorParameters{}, settings);
  // Allowed penetration of a stop: the static compression under the stall force plus the
  // impact overshoot of the no-load speed on the contact spring, v sqrt(m/k).
  const PlantCapability cap = assess_plant(p);
  const double k = p.load.end_stop_stiffness_N_per_m;
  const double penetration =
      cap.max_force_N / k + cap.max_no_load_velocity_m_per_s * std::sqrt(p.load.mass_kg / k);
  const double limit = 0.5 * p.cylinder.stroke_m;
  PlantState x = plant.rest_state(0.0);
  double max_position = 0.0, min_position = 0.0, min_pressure = 1e30, max_pressure = -1e30;
  double min_volume = 1e30;
  const std::int64_t ticks = 1000;  // 1 s at each polarity
  for (std::int64_t k_tick = 0; k_tick < 2 * ticks; ++k_tick) {
    const double u = k_tick < ticks ? 10.0 : -10.0;
    ASSERT_TRUE(simulator.advance_plant(x, k_tick, u));
    for (int i = 0; i < PlantState::kSize; ++i) ASSERT_TRUE(std::isfinite(x[i])) << k_tick;
    max_position = std::max(max_position, x.position());
    min_position = std::min(min_position, x.position());
    min_pressure = std::min({min_pressure, x.pressure1(), x.pressure2()});
    max_pressure = std::max({max_pressure, x.pressure1(), x.pressure2()});
    const auto v = cylinder::chamber_volumes(x.position(), p.cylinder);
    min_volume = std::min({min_volume, v.chamber1_m3, v.chamber2_m3});
  }
  // Both stops were reached, and neither was passed by more than the computed penetration
  // (0.27 mm static + 0.19 mm impact).
  EXPECT_GT(max_position, limit);
  EXPECT_LT(min_position, -limit);
  EXPECT_LE(max_position, limit + penetration);
  EXPECT_GE(min_position, -limit - penetration);
  EXPECT_GE(min_pressure, p.fluid.cavitation_pressure_Pa);
  EXPECT_LE(max_pressure, 1.1 * p.fluid.supply_pressure_Pa);
  EXPECT_GT(min_volume, cap.dead_volume_m3 - p.cylinder.piston_area_m2 * penetration);
  EXPECT_GT(min_volume, 0.0);
  // Resting on the lower stop, pressed by (nearly) the stall force. (At the default step the
  // drained chamber is outside RK4's stability limit at its dead volume, so it rattles in a
  // bounded numerical limit cycle: sim/integrator_test.cpp, StallOnAnEndStop*.)
  EXPECT_LT(x.load_pressure(), -0.85 * p.fluid.supply_pressure_Pa);
}

TEST(EndStops, ContactForceOnlyPushesAndVanishesInsideTheStroke) {
  const LoadParameters stop;
  const double stroke = 0.16;
  EXPECT_EQ(load::end_stop_force_N(0.079, 1.0, stop, stroke), 0.0);
  EXPECT_GT(load::end_stop_force_N(0.0801, 0.0, stop, stroke), 0.0);
  EXPECT_LT(load::end_stop_force_N(-0.0801, 0.0, stop, stroke), 0.0);
  // Leaving the stop fast: damping would pull; the contact lets go instead.
  EXPECT_EQ(load::end_stop_force_N(0.0801, -1.0, stop, stroke), 0.0);
  EXPECT_NEAR(load::end_stop_force_N(0.0801, 0.0, stop, stroke), 1.0e-4 * stop.end_stop_stiffness_N_per_m,
              1e-3);
}

TEST(PressureBounds, CavitationBoundStopsAFallingPressure) {
  const PlantParameters p;
  const Plant plant(p);
  PlantState x = plant.rest_state(0.0);
  x.pressure2() = p.fluid.cavitation_pressure_Pa;  // chamber 2 at the bound ...
  x.velocity() = -0.2;                             // ... and expanding fast, valve closed
  const PlantState rate = plant.derivative(x, PlantInput{0.0, 0.0});
  EXPECT_EQ(rate.pressure2(), 0.0);
  EXPECT_GT(rate.pressure1(), 0.0);  // v < 0 compresses chamber 1 (V_1 = V_0 + A x falls)
  // Just above the bound the pressure still falls: the bound is not a clamp on the dynamics.
  x.pressure2() = p.fluid.cavitation_pressure_Pa + 1.0e3;
  EXPECT_LT(plant.derivative(x, PlantInput{0.0, 0.0}).pressure2(), 0.0);
  // A step that overshoots the bound is projected back onto it.
  x.pressure2() = p.fluid.cavitation_pressure_Pa - 5.0e3;
  plant.constrain(x, PlantInput{0.0, 0.0});
  EXPECT_EQ(x.pressure2(), p.fluid.cavitation_pressure_Pa);
}

TEST(SpoolDynamics, SecondOrderSpoolRingsAt150RadPerSecondAndStaysWithinItsTravel) {
  PlantParameters p;
  p.valve.dynamics = ValveDynamics::kSecondOrder;
  p.valve.damping_ratio = 0.3;  // under-damped enough to overshoot the travel at full command
  const Plant plant(p);
  PlantState x = plant.rest_state(0.0);
  double max_spool = 0.0, first_peak_time = 0.0, peak = 0.0;
  integrate(plant, x, PlantInput{10.0, 0.0}, 1.0e-5, 10000, [&](double t, const PlantState& s) {
    max_spool = std::max(max_spool, s.spool_position());
    if (s.spool_position() > peak + 1e-15) {
      peak = s.spool_position();
      first_peak_time = t;
    }
  });
  EXPECT_LE(max_spool, p.valve.max_spool_travel_m);  // saturated at the mechanical stop
  EXPECT_DOUBLE_EQ(max_spool, p.valve.max_spool_travel_m);
  // Unsaturated: the time to the first peak of a second-order lag is pi / omega_d.
  peak = 0.0;
  first_peak_time = 0.0;
  integrate(plant, x, PlantInput{2.0, 0.0}, 1.0e-6, 40000, [&](double t, const PlantState& s) {
    if (s.spool_position() > peak) {
      peak = s.spool_position();
      first_peak_time = t;
    }
  });
  const double wd = 150.0 * std::sqrt(1.0 - 0.3 * 0.3);
  EXPECT_NEAR(first_peak_time, std::numbers::pi / wd, 2.0e-5);
  const double target = valve::spool_gain_m_per_V(p.valve) * 2.0;
  EXPECT_NEAR(peak / target, 1.0 + std::exp(-0.3 * std::numbers::pi / std::sqrt(1.0 - 0.09)), 1e-4);
}

}  // namespace
}  // namespace hydrosteer::model
