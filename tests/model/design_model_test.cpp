// The third-order design model (paper eqs. 7-9) against the full two-chamber plant, and each
// correction of the paper's printed coefficients (docs/model.md, "Corrections").
#include "hydrosteer/model/design_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hydrosteer/model/cylinder.hpp"
#include "hydrosteer/model/plant.hpp"

namespace hydrosteer::model {
namespace {

/// Jerk of the full model, from the derivative of eq. (4):
///   m a' = A (p_1' - p_2') - B a - k_s v - F_L'.
double full_jerk(const Plant& plant, const PlantState& x, double u, double force,
                 double force_rate) {
  const auto& p = plant.parameters();
  PlantState s = x;
  plant.constrain(s, PlantInput{u, force});
  const PlantInput input{u, force};
  const PlantState rate = plant.derivative(s, input);
  const double a = plant.acceleration(s, input);
  return (p.cylinder.piston_area_m2 * (rate.pressure1() - rate.pressure2()) -
          p.load.viscous_damping_N_s_per_m * a - p.load.stiffness_N_per_m * s.velocity() -
          force_rate) / p.load.mass_kg;
}

/// A state at (x, v) whose load pressure gives acceleration `a` under force F, with
/// p_1 + p_2 = p_s (the symmetric condition of the load-flow law).
PlantState state_with(const PlantParameters& p, double x, double v, double a, double force) {
  const double pl = (p.load.mass_kg * a + p.load.viscous_damping_N_s_per_m * v +
                     p.load.stiffness_N_per_m * x + force) / p.cylinder.piston_area_m2;
  PlantState s;
  s.position() = x;
  s.velocity() = v;
  s.pressure1() = 0.5 * (p.fluid.supply_pressure_Pa + pl);
  s.pressure2() = 0.5 * (p.fluid.supply_pressure_Pa - pl);
  return s;
}

double design_jerk(const DesignModel& d, const PlantState& s, double a, double u, double force,
                   double force_rate) {
  return d.jerk(s.position(), s.velocity(), a, u, s.load_pressure(), force, force_rate);
}

TEST(DesignModel, PredictsTheFullModelJerkNearTheCentre) {
  PlantParameters p;
  p.load.stiffness_N_per_m = 2.0e5;  // exercise theta_1 and the k_s part of theta_2
  const Plant plant(p);
  const DesignModel d = DesignModel::from(p);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> position(-1.0e-3, 1.0e-3);  // |A x| < 0.012 V_t/2
  std::uniform_real_distribution<double> velocity(-0.2, 0.2);
  std::uniform_real_distribution<double> acceleration(-20.0, 20.0);
  std::uniform_real_distribution<double> voltage(-10.0, 10.0);
  std::uniform_real_distribution<double> force(-5.0e3, 5.0e3);
  double worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    const double x = position(rng), v = velocity(rng), a = acceleration(rng), u = voltage(rng);
    const double f = force(rng), df = 10.0 * force(rng);
    const PlantState s = state_with(p, x, v, a, f);
    const double full = full_jerk(plant, s, u, f, df);
    const double model = design_jerk(d, s, a, u, f, df);
    // Relative to the scale of the jerk (the hydraulic term A p_L'/m at this opening).
    const double scale = std::abs(full) + 4.0 * p.fluid.bulk_modulus_Pa *
                                              p.cylinder.piston_area_m2 * p.cylinder.piston_area_m2 *
                                              std::abs(v) / (p.cylinder.total_volume_m3 * p.load.mass_kg);
    worst = std::max(worst, std::abs(full - model) / scale);
  }
  // The only differences left are O((A x / (V_t/2))^2) = 1.35e-4 from the chamber volumes.
  EXPECT_LT(worst, 2.0e-4) << "worst relative jerk error " << worst;
}

TEST(DesignModel, IsExactAtTheCentreWithSymmetricPressures) {
  PlantParameters p;
  p.cylinder.external_leakage_m3_per_s_Pa = 3.0e-12;  // C_tp includes C_ep / 2
  const Plant plant(p);
  const DesignModel d = DesignModel::from(p);
  for (double u : {-6.0, 0.0, 2.5, 10.0}) {
    const PlantState s = state_with(p, 0.0, 0.08, -12.0, 2.0e3);
    const double full = full_jerk(plant, s, u, 2.0e3, 500.0);
    EXPECT_NEAR(design_jerk(d, s, -12.0, u, 2.0e3, 500.0) / full, 1.0, 1e-9) << u;
  }
}

TEST(DesignModel, ValidityShrinksWithPistonOffsetAsOneMinusEpsilonSquared) {
  // Off centre, p_L' = beta N (1/V_1 + 1/V_2) = (4 beta N / V_t) / (1 - eps^2) with
  // eps = A x / (V_t / 2), while eq. (7) keeps 4 beta / V_t. For a state with v = a = 0 the
  // full jerk is A p_L'/m, so the design model under-predicts it by the factor (1 - eps^2):
  // 1 % error at eps = 0.1 (x = 8.6 mm), 10 % at 0.3 (26 mm), 33 % at 0.5 (43 mm) and a factor
  // 7.3 at the end stop (eps = 0.93, x = 80 mm).
  PlantParameters p;
  p.cylinder.external_leakage_m3_per_s_Pa = 0.0;  // equal net flows into both chambers
  const Plant plant(p);
  const DesignModel d = DesignModel::from(p);
  const double v0 = cylinder::centred_chamber_volume_m3(p.cylinder);
  for (double eps : {0.01, 0.1, 0.3, 0.5, 0.9}) {
    const double x = eps * v0 / p.cylinder.piston_area_m2;
    const PlantState s = state_with(p, x, 0.0, 0.0, 1.0e3);
    const double full = full_jerk(plant, s, 4.0, 1.0e3, 0.0);
    const double model = design_jerk(d, s, 0.0, 4.0, 1.0e3, 0.0);
    EXPECT_NEAR(model / full, 1.0 - eps * eps, 1e-9) << "eps " << eps;
  }
  EXPECT_LT(1.0 / (1.0 - 0.1 * 0.1) - 1.0, 0.0102);
}

TEST(DesignModelCorrections, Theta2IsNegativeAPureVelocityStateDecelerates) {
  // x = 0, v = v0, a = 0, valve closed: the moving piston compresses chamber 2, p_L falls, so
  // the jerk is theta_2 v0 < 0. The paper's printed +theta_2 would predict the opposite sign.
  PlantParameters p;
  p.load.stiffness_N_per_m = 1.0e5;
  const Plant plant(p);
  const DesignModel d = DesignModel::from(p);
  const double v0 = 0.1;
  const PlantState s = state_with(p, 0.0, v0, 0.0, 0.0);
  const double full = full_jerk(plant, s, 0.0, 0.0, 0.0);
  EXPECT_LT(d.theta2_per_s2, 0.0);
  EXPECT_NEAR(d.theta2_per_s2 * v0 / full, 1.0, 1e-9);
  const double paper_theta2 = -d.theta2_per_s2;
  EXPECT_GT(std::abs(paper_theta2 * v0 - full), std::abs(full));  // wrong by 2x its size
}

TEST(DesignModelCorrections, Theta3IsNegativeAPureAccelerationStateDecays) {
  PlantParameters p;
  p.cylinder.internal_leakage_m3_per_s_Pa = 5.0e-12;  // leakage part of theta_3 visible
  const Plant plant(p);
  const DesignModel d = DesignModel::from(p);
  const double a0 = 30.0;
  const PlantState s = state_with(p, 0.0, 0.0, a0, 0.0);
  const double full = full_jerk(plant, s, 0.0, 0.0, 0.0);
  EXPECT_LT(d.theta3_per_s, 0.0);
  EXPECT_NEAR(d.theta3_per_s * a0 / full, 1.0, 1e-9);
  // -(B/m + 4 beta C_tp / V_t) with both parts: B/m = 56.5 1/s, leakage part 22.6 1/s.
  const double expected = -(p.load.viscous_damping_N_s_per_m / p.load.mass_kg +
                            4.0 * p.fluid.bulk_modulus_Pa * total_leakage(p.cylinder) /
                                p.cylinder.total_volume_m3);
  EXPECT_NEAR(d.theta3_per_s / expected, 1.0, 1e-12);
}

TEST(DesignModelCorrections, InputGainUsesValveGainKvAndHasTheRightDimension) {
  // g = 4 beta A K_v sqrt(p_s - sgn(u) p_L) / (m V_t), K_v = C_d w k_xv / sqrt(rho): jerk per
  // volt. Checked against the full model at both signs of u under a load pressure.
  const PlantParameters p;
  const Plant plant(p);
  const DesignModel d = DesignModel::from(p);
  const double force = 8.0e3;  // p_L = 2.2 MPa holds it (a = 0, v = 0)
  const PlantState s = state_with(p, 0.0, 0.0, 0.0, force);
  for (double u : {-5.0, 5.0}) {
    const double full = full_jerk(plant, s, u, force, 0.0) - full_jerk(plant, s, 0.0, force, 0.0);
    EXPECT_NEAR(d.input_gain(u, s.load_pressure()) * u / full, 1.0, 1e-9) << u;
  }
  const double kv = p.valve.discharge_coefficient * p.valve.area_gradient_m *
                    (p.valve.max_spool_travel_m / p.valve.max_control_voltage_V) /
                    std::sqrt(p.fluid.density_kg_per_m3);
  EXPECT_NEAR(load_flow_gain(p) / kv, 1.0, 1e-12);
  const double g0 = 4.0 * p.fluid.bulk_modulus_Pa * p.cylinder.piston_area_m2 * kv *
                    std::sqrt(p.fluid.supply_pressure_Pa) /
                    (p.load.mass_kg * p.cylinder.total_volume_m3);
  EXPECT_NEAR(d.nominal_input_gain() / g0, 1.0, 1e-12);
  // The paper's printed g = sqrt(p_s - sgn(u) p_L)(B/m + 4 beta C_tp A/(m V_t)) has units
  // sqrt(Pa)/s, not m/(s^3 V): it contains no valve gain at all, so no test can match it.
}

TEST(DesignModelCorrections, DisturbanceUsesTheFirstDerivativeOfTheForce) {
  // A ramp force F_L' = 2e4 N/s changes the jerk by -F_L'/m = -200 m/s^3 in both models.
  const PlantParameters p;
  const Plant plant(p);
  const DesignModel d = DesignModel::from(p);
  const PlantState s = state_with(p, 0.0, 0.05, 1.0, 3.0e3);
  const double rate = 2.0e4;
  const double full_change = full_jerk(plant, s, 1.0, 3.0e3, rate) - full_jerk(plant, s, 1.0, 3.0e3, 0.0);
  const double model_change = design_jerk(d, s, 1.0, 1.0, 3.0e3, rate) - design_jerk(d, s, 1.0, 1.0, 3.0e3, 0.0);
  EXPECT_NEAR(full_change, -rate / p.load.mass_kg, 1e-9);
  EXPECT_NEAR(model_change, -rate / p.load.mass_kg, 1e-9);
}

TEST(DesignModelCorrections, ForceTermOfDisturbanceIsNegativeLeakageOfTheHoldingPressure) {
  // Holding F_L at rest needs p_L = F_L/A, whose leakage C_tp p_L makes the piston sag:
  // jerk = -4 beta C_tp F_L/(m V_t) (the paper prints +).
  PlantParameters p;
  p.cylinder.internal_leakage_m3_per_s_Pa = 1.0e-11;
  const Plant plant(p);
  const DesignModel d = DesignModel::from(p);
  const double force = 10.0e3;
  const PlantState s = state_with(p, 0.0, 0.0, 0.0, force);
  const double full = full_jerk(plant, s, 0.0, force, 0.0);
  EXPECT_LT(full, 0.0);
  EXPECT_NEAR(d.disturbance(force, 0.0) / full, 1.0, 1e-9);
}

TEST(CylinderCorrections, ChamberTwoLeaksAtItsOwnPressure) {
  // Eq. (6) prints C_ep p_1 for chamber 2; the seal of chamber 2 leaks at p_2. With a large
  // C_ep, no internal leakage, valve closed and the piston at rest: p_2' = -beta C_ep p_2 / V_2.
  PlantParameters p;
  p.cylinder.external_leakage_m3_per_s_Pa = 1.0e-11;
  p.cylinder.internal_leakage_m3_per_s_Pa = 0.0;
  const Plant plant(p);
  PlantState s = plant.rest_state(0.0);
  s.pressure1() = 10.0e6;
  s.pressure2() = 2.0e6;
  const PlantState rate = plant.derivative(s, PlantInput{0.0, 0.0});
  const double v0 = cylinder::centred_chamber_volume_m3(p.cylinder);
  const double beta = p.fluid.bulk_modulus_Pa;
  EXPECT_NEAR(rate.pressure2() / (-beta * 1.0e-11 * 2.0e6 / v0), 1.0, 1e-12);
  EXPECT_NEAR(rate.pressure1() / (-beta * 1.0e-11 * 10.0e6 / v0), 1.0, 1e-12);
  // The printed form would be five times larger here (p_1 / p_2 = 5) and of the other sign.
}

TEST(ParameterCorrections, TablePrintedVolumeIsRejectedBecauseItCannotHoldTheStroke) {
  PlantParameters p;
  EXPECT_TRUE(validate(p).empty());
  p.cylinder.total_volume_m3 = 0.62e-4;  // Table 1 as printed: 17 mm of swept length
  const auto errors = validate(p);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().key, "cylinder.stroke_m");
  EXPECT_THROW(Plant{p}, std::invalid_argument);
  // The corrected 0.62e-3 m^3 leaves 22 cm^3 of dead volume per chamber at the 0.16 m stroke.
  EXPECT_NEAR(cylinder::dead_volume_m3(PlantParameters{}.cylinder), 22.0e-6, 1e-12);
}

TEST(ParameterCorrections, SoftEndStopsAreRejected) {
  PlantParameters p;
  p.load.end_stop_stiffness_N_per_m = 1.0e6;  // 54 mm under the stall force: through the wall
  const auto errors = validate(p);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().key, "load.end_stop_stiffness_N_per_m");
}

TEST(DesignModel, FlooredInputGainEqualsGAwayFromSupplyAndIsBoundedNearIt) {
  const DesignModel model = DesignModel::from(PlantParameters{});
  // Far from the floor it is g(x) of eq. 8 for that sign of u.
  EXPECT_DOUBLE_EQ(model.input_gain_floored(1.0, 3.0e6, 0.05), model.input_gain(1.0, 3.0e6));
  EXPECT_DOUBLE_EQ(model.input_gain_floored(-1.0, 3.0e6, 0.05), model.input_gain(-1.0, 3.0e6));
  // At p_L >= p_s the radicand would vanish; the floor keeps 1/g0 finite:
  // g0 = c sqrt(0.05 p_s).
  const double floored = model.input_gain_floored(1.0, 20.0e6, 0.05);
  EXPECT_DOUBLE_EQ(floored, model.input_gain_coefficient * std::sqrt(0.05 * model.supply_pressure_Pa));
  EXPECT_EQ(model.input_gain(1.0, 20.0e6), 0.0);
}

}  // namespace
}  // namespace hydrosteer::model
