// Plant capability (model/feasibility.hpp) and reference feasibility (analysis/feasibility.hpp)
// against hand-derived figures. The reference values in comments are for the default rig.
#include "hydrosteer/model/feasibility.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <string>

#include "hydrosteer/analysis/feasibility.hpp"
#include "hydrosteer/model/design_model.hpp"
#include "hydrosteer/model/plant.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::model {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

TEST(PlantCapability, DefaultRigFiguresFollowFromTable1) {
  const PlantParameters p;
  const PlantCapability c = assess_plant(p);
  const double cdw = p.valve.discharge_coefficient * p.valve.area_gradient_m * p.valve.max_spool_travel_m;
  const double rho = p.fluid.density_kg_per_m3;
  // Rated: C_d w x_max sqrt(7 MPa / rho) = 6.670e-4 m^3/s (40.0 L/min).
  EXPECT_NEAR(c.rated_flow_m3_per_s, cdw * std::sqrt(7.0e6 / rho), 1e-12);
  // No load at 15 MPa: 9.763e-4 m^3/s (58.6 L/min), 0.271 m/s.
  EXPECT_NEAR(c.no_load_flow_m3_per_s, cdw * std::sqrt(15.0e6 / rho), 1e-12);
  EXPECT_NEAR(c.max_no_load_velocity_m_per_s, c.no_load_flow_m3_per_s / 3.6e-3, 1e-12);
  EXPECT_NEAR(c.max_force_N, 15.0e6 * 3.6e-3, 1e-6);  // 54 kN
  // sqrt(4 * 7e8 * 3.6e-3^2 / (0.62e-3 * 100)) = 765.0 rad/s (121.8 Hz).
  EXPECT_NEAR(c.hydraulic_natural_frequency_rad_per_s, 765.04, 0.01);
  // Merritt: zeta = B/(4A) sqrt(V_t/(beta m)) + C_tp/A sqrt(beta m / V_t) = 0.0369 + 0.0006.
  const double vt = 0.62e-3, beta = 7.0e8, m = 100.0, area = 3.6e-3;
  const double merritt = 5652.0 / (4.0 * area) * std::sqrt(vt / (beta * m)) +
                         total_leakage(p.cylinder) / area * std::sqrt(beta * m / vt);
  EXPECT_NEAR(c.hydraulic_damping_ratio / merritt, 1.0, 1e-9);
  EXPECT_NEAR(c.dead_volume_m3, 0.31e-3 - 3.6e-3 * 0.08, 1e-15);
  // Note 2: the 0.1 m, 1 Hz reference is far beyond the valve.
  EXPECT_LT(c.max_amplitude_at_1Hz_m, 0.05);
  EXPECT_GT(c.max_amplitude_at_1Hz_m, 0.03);
}

TEST(PlantCapability, OneHertzAmplitudeWithoutInertiaSolvesTheDampingQuadratic) {
  // With negligible mass and no leakage the worst phase is peak velocity, where the valve must
  // deliver A X w at p_L = B X w / A:  A^2 w^2 X^2 = K^2 (p_s - B w X / A). Positive root:
  //   X = (-K^2 B w / A + sqrt(K^4 B^2 w^2 / A^2 + 4 A^2 w^2 K^2 p_s)) / (2 A^2 w^2).
  PlantParameters p;
  p.load.mass_kg = 1.0e-6;
  p.cylinder.internal_leakage_m3_per_s_Pa = 0.0;
  p.cylinder.external_leakage_m3_per_s_Pa = 0.0;
  p.load.end_stop_damping_N_s_per_m = 0.0;
  const double k = load_flow_gain(p) * p.valve.max_control_voltage_V;
  const double area = p.cylinder.piston_area_m2, b = p.load.viscous_damping_N_s_per_m;
  const double ps = p.fluid.supply_pressure_Pa;
  for (double f : {0.5, 1.0, 2.0}) {
    const double w = kTwoPi * f;
    const double qa = area * area * w * w, qb = k * k * b * w / area;
    const double expected = (-qb + std::sqrt(qb * qb + 4.0 * qa * k * k * ps)) / (2.0 * qa);
    EXPECT_NEAR(max_sine_amplitude_m(p, f) / expected, 1.0, 1e-9) << f;
  }
  // Without damping either it is the no-load speed over w: 43.2 mm at 1 Hz.
  p.load.viscous_damping_N_s_per_m = 0.0;
  EXPECT_NEAR(max_sine_amplitude_m(p, 1.0) / (k * std::sqrt(ps) / (area * kTwoPi)), 1.0, 1e-9);
}

TEST(PlantCapability, InertiaAndDampingReduceTheAmplitudeBelowTheNoLoadBound) {
  const PlantParameters p;
  const PlantCapability c = assess_plant(p);
  const double no_load = c.max_no_load_velocity_m_per_s / kTwoPi;  // 43.2 mm
  EXPECT_LT(c.max_amplitude_at_1Hz_m, no_load);
  EXPECT_GT(c.max_amplitude_at_1Hz_m, 0.95 * no_load);  // B v / A is only ~0.4 MPa of 15
  // Heavier load: lower amplitude.
  PlantParameters heavy = p;
  heavy.load.mass_kg = 5000.0;
  EXPECT_LT(max_sine_amplitude_m(heavy, 1.0), c.max_amplitude_at_1Hz_m);
}

TEST(PlantCapability, LaminarEigenvalueIsTheJacobianOfThePressureDynamics) {
  // d p_1'/d p_1 at p_1 = p_s with the valve fully open (P -> A edge at zero drop), centred,
  // from a central difference of Plant::derivative, against the closed form.
  const PlantParameters p;
  const Plant plant(p);
  PlantState s = plant.rest_state(0.0);
  const PlantInput full{10.0, 0.0};
  plant.constrain(s, full);
  s.pressure1() = p.fluid.supply_pressure_Pa;
  const double dp = 10.0;  // Pa, deep inside the 1e5 Pa laminar region
  PlantState up = s, down = s;
  up.pressure1() += dp;
  down.pressure1() -= dp;
  const double jacobian =
      (plant.derivative(up, full).pressure1() - plant.derivative(down, full).pressure1()) / (2.0 * dp);
  const PlantCapability c = assess_plant(p);
  EXPECT_NEAR(-jacobian / c.laminar_eigenvalue_centred_per_s, 1.0, 1e-6);
  // 3183 1/s centred -> RK4 needs h <= 0.875 ms; 44 800 1/s at the dead volume -> 62 us.
  EXPECT_NEAR(c.laminar_eigenvalue_centred_per_s, 3182.6, 1.0);
  EXPECT_NEAR(c.rk4_max_step_centred_s, kRk4RealStabilityLimit / c.laminar_eigenvalue_centred_per_s, 1e-15);
  EXPECT_NEAR(c.laminar_eigenvalue_at_end_stop_per_s / c.laminar_eigenvalue_centred_per_s,
              0.31e-3 / c.dead_volume_m3, 1e-9);
  // RK4's stability polynomial has modulus 1 at the stated limit on the negative real axis.
  const double z = -kRk4RealStabilityLimit;
  EXPECT_NEAR(std::abs(1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0), 1.0, 1e-8);
}

}  // namespace
}  // namespace hydrosteer::model

namespace hydrosteer::analysis {
namespace {

TEST(ReferenceFeasibility, PaperReferenceSaturatesTheValveAndOverrunsTheStroke) {
  const model::PlantParameters p;
  const FeasibilityReport r =
      assess(p, sim::SineReference{0.1, 1.0, 0.0, 0.0}, sim::Disturbance{}, 6.0);
  EXPECT_FALSE(r.feasible);
  EXPECT_NEAR(r.reference.peak_position_m, 0.1, 1e-9);
  EXPECT_NEAR(r.reference.peak_velocity_m_per_s, 0.1 * 2.0 * std::numbers::pi, 1e-9);
  EXPECT_NEAR(r.reference.stroke_utilisation, 0.1 / 0.08, 1e-9);
  // At peak velocity: Q = A v + C_tp B v / A = 2.262e-3 m^3/s (136 L/min) against
  // K sqrt(p_s - B v / A) = 9.44e-4 m^3/s: utilisation 2.40.
  const double v = 0.1 * 2.0 * std::numbers::pi;
  const double pl = p.load.viscous_damping_N_s_per_m * v / p.cylinder.piston_area_m2;
  const double q = p.cylinder.piston_area_m2 * v + model::total_leakage(p.cylinder) * pl;
  const double available = model::load_flow_gain(p) * 10.0 * std::sqrt(p.fluid.supply_pressure_Pa - pl);
  EXPECT_GE(r.reference.valve_utilisation, q / available * (1.0 - 1e-9));
  EXPECT_NEAR(r.reference.valve_utilisation, q / available, 0.01 * q / available);
  int failures = 0;
  bool says_saturates = false;
  for (const auto& line : r.findings) {
    if (line.rfind("FAIL", 0) == 0) ++failures;
    if (line.find("valve saturates") != std::string::npos) says_saturates = true;
  }
  EXPECT_EQ(failures, 2);  // valve and stroke; the force is fine (1 MPa of 15)
  EXPECT_TRUE(says_saturates);
}

TEST(ReferenceFeasibility, AmplitudeOfThePlantCapabilityIsExactlyTheValveLimit) {
  // Two routes to the same limit: the closed-form per-phase root (assess_plant) and the
  // demand scan of a reference (assess). At the limit the utilisation is 1.
  const model::PlantParameters p;
  const double limit = model::assess_plant(p).max_amplitude_at_1Hz_m;
  const auto at = [&](double amplitude) {
    return assess(p, sim::SineReference{amplitude, 1.0, 0.0, 0.0}, sim::Disturbance{}, 2.0);
  };
  EXPECT_NEAR(at(limit).reference.valve_utilisation, 1.0, 1e-4);
  EXPECT_TRUE(at(0.99 * limit).feasible);
  EXPECT_FALSE(at(1.01 * limit).feasible);
}

TEST(ReferenceFeasibility, ModestSineIsFeasibleAndStallingForceIsNot) {
  const model::PlantParameters p;
  const FeasibilityReport ok =
      assess(p, sim::SineReference{0.02, 1.0, 0.0, 0.0}, sim::Disturbance{}, 6.0);
  EXPECT_TRUE(ok.feasible);
  for (const auto& line : ok.findings) EXPECT_EQ(line.find("FAIL"), std::string::npos) << line;
  // A 60 kN load exceeds the 54 kN stall force.
  const FeasibilityReport stalled = assess(p, sim::SineReference{0.02, 1.0, 0.0, 0.0},
                                           sim::Disturbance{sim::ConstantForce{60.0e3}}, 6.0);
  EXPECT_FALSE(stalled.feasible);
  EXPECT_GT(stalled.reference.peak_required_load_pressure_Pa, p.fluid.supply_pressure_Pa);
}

TEST(ReferenceFeasibility, RejectsANonPositiveHorizon) {
  EXPECT_THROW((void)assess(model::PlantParameters{}, sim::SineReference{}, sim::Disturbance{}, 0.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace hydrosteer::analysis

namespace hydrosteer::model {
namespace {

TEST(PlantStiffness, PressureStiffnessIsTheDiagonalOfTheJacobian) {
  const PlantParameters p;
  const Plant plant(p);
  struct Case {
    double x, p1, p2, u;
  };
  for (const Case c : {Case{0.0, 14.99e6, 0.01e6, 10.0}, Case{0.05, 9.0e6, 4.0e6, 3.0},
                       Case{-0.079, 2.0e6, 0.02e6, -10.0}, Case{0.02, 7.5e6, 7.5e6, 0.0}}) {
    PlantState s = plant.rest_state(c.x);
    s.pressure1() = c.p1;
    s.pressure2() = c.p2;
    const PlantInput input{c.u, 0.0};
    plant.constrain(s, input);
    double worst = 0.0;
    for (int i : {2, 3}) {
      PlantState up = s, down = s;
      const double dp = 1.0;
      up[i] += dp;
      down[i] -= dp;
      worst = std::max(worst, std::abs((plant.derivative(up, input)[i] -
                                        plant.derivative(down, input)[i]) / (2.0 * dp)));
    }
    EXPECT_NEAR(plant.pressure_stiffness_per_s(s, input) / worst, 1.0, 1e-5) << c.x << " " << c.u;
  }
  // The bound holds for every pressure pair at a position and opening, and is attained.
  for (double x : {-0.079, 0.0, 0.03}) {
    for (double u : {-10.0, 4.0}) {
      PlantState t = plant.rest_state(x);
      const PlantInput input{u, 0.0};
      plant.constrain(t, input);
      const double bound = plant.pressure_stiffness_bound_per_s(t, input);
      double largest = 0.0;
      for (double p1 : {-0.05e6, 0.0, 0.04e6, 3.0e6, 7.5e6, 14.97e6, 15.0e6}) {
        for (double p2 : {-0.05e6, 0.0, 0.04e6, 3.0e6, 7.5e6, 14.97e6, 15.0e6}) {
          t.pressure1() = p1;
          t.pressure2() = p2;
          largest = std::max(largest, plant.pressure_stiffness_per_s(t, input));
          EXPECT_LE(plant.pressure_stiffness_per_s(t, input), bound * (1.0 + 1e-12));
        }
      }
      EXPECT_NEAR(largest / bound, 1.0, 1e-9) << x << " " << u;
    }
  }
  // At the laminar worst case it is the capability figure.
  PlantState s = plant.rest_state(0.0);
  s.pressure1() = p.fluid.supply_pressure_Pa;
  s.pressure2() = p.fluid.return_pressure_Pa;
  EXPECT_NEAR(plant.pressure_stiffness_per_s(s, PlantInput{10.0, 0.0}) /
                  assess_plant(p).laminar_eigenvalue_centred_per_s, 1.0, 1e-12);
}

}  // namespace
}  // namespace hydrosteer::model

// Issue 22 item 14: the 1 Hz amplitude of a spring load without leakage was reported as 0 mm
// (the quadratic's root cancelled where the flow vanishes at the turning point).
namespace hydrosteer::analysis {
namespace {

TEST(ReferenceFeasibility, SpringLoadWithoutLeakageHasItsValveLimitNotZero) {
  model::PlantParameters p;
  p.load.stiffness_N_per_m = 2.0e5;  // 6 kN at 30 mm, the reproduction's elastic load
  p.cylinder.internal_leakage_m3_per_s_Pa = 0.0;
  p.cylinder.external_leakage_m3_per_s_Pa = 0.0;
  const double limit = model::assess_plant(p).max_amplitude_at_1Hz_m;
  std::printf("spring load, no leakage: largest 1 Hz sine %.4f mm\n", limit * 1e3);
  EXPECT_GT(limit, 0.03);
  // A vanishing leakage changes it vanishingly (1e-15 m^3/s/Pa: the same to 1e-6).
  model::PlantParameters leaky = p;
  leaky.cylinder.internal_leakage_m3_per_s_Pa = 1.0e-15;
  EXPECT_NEAR(model::assess_plant(leaky).max_amplitude_at_1Hz_m / limit, 1.0, 1e-6);
  // The demand scan (an independent route) puts the valve at its limit there.
  const auto at = [&](double amplitude) {
    return assess(p, sim::SineReference{amplitude, 1.0, 0.0, 0.0}, sim::Disturbance{}, 2.0);
  };
  EXPECT_NEAR(at(limit).reference.valve_utilisation, 1.0, 1e-4);
  EXPECT_TRUE(at(0.99 * limit).feasible);
  EXPECT_FALSE(at(1.01 * limit).feasible);
}

}  // namespace
}  // namespace hydrosteer::analysis

// Issue 22 item 13: every stiff mode counts, the spool's included.
namespace hydrosteer::model {
namespace {

TEST(PlantStiffness, SpoolStiffnessIsTheFastestEigenvalueOfThePlantsSpoolBlock) {
  for (const double zeta : {5.0, 1.0, 0.7, 0.2}) {
    PlantParameters p;
    p.valve.dynamics = ValveDynamics::kSecondOrder;
    p.valve.natural_frequency_rad_per_s = 1500.0;
    p.valve.damping_ratio = zeta;
    const Plant plant(p);
    PlantState s = plant.rest_state(0.0);
    const PlantInput input{0.5, 0.0};
    // The spool block of Plant::derivative's Jacobian (central differences), its eigenvalues.
    const auto column = [&](int j, double d) {
      PlantState up = s, down = s;
      up[j] += d;
      down[j] -= d;
      const PlantState a = plant.derivative(up, input), b = plant.derivative(down, input);
      return std::array<double, 2>{(a[4] - b[4]) / (2.0 * d), (a[5] - b[5]) / (2.0 * d)};
    };
    const auto cx = column(4, 1.0e-7), cv = column(5, 1.0e-4);
    const double trace = cx[0] + cv[1], det = cx[0] * cv[1] - cv[0] * cx[1];
    const double disc = trace * trace - 4.0 * det;
    const double largest = disc >= 0.0 ? (std::abs(trace) + std::sqrt(disc)) / 2.0 : std::sqrt(det);
    EXPECT_NEAR(spool_stiffness_per_s(p.valve) / largest, 1.0, 1e-6) << zeta;
  }
  PlantParameters overdamped;
  overdamped.valve.dynamics = ValveDynamics::kSecondOrder;
  overdamped.valve.natural_frequency_rad_per_s = 1500.0;
  overdamped.valve.damping_ratio = 5.0;
  const PlantCapability c = assess_plant(overdamped);
  EXPECT_NEAR(c.spool_eigenvalue_per_s, 14848.47, 0.01);  // 1500 (5 + sqrt 24)
  EXPECT_NEAR(c.rk4_max_step_spool_s, kRk4RealStabilityLimit / c.spool_eigenvalue_per_s, 1e-15);
  EXPECT_EQ(spool_stiffness_per_s(PlantParameters{}.valve), 0.0);  // static valve
}

TEST(PlantStiffness, Rk4StepLimitIsOnTheStabilityRegionsBoundaryInEveryDirection) {
  const auto amplification = [](std::complex<double> z) {
    return std::abs(1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0);
  };
  EXPECT_NEAR(rk4_max_step_s(-1.0, 0.0), kRk4RealStabilityLimit, 1e-8);
  double narrowest = 10.0;
  for (double degrees = 91.0; degrees <= 180.0; degrees += 1.0) {
    const double angle = degrees * std::numbers::pi / 180.0;
    const std::complex<double> lambda = 1000.0 * std::polar(1.0, angle);
    const double h = rk4_max_step_s(lambda.real(), lambda.imag());
    EXPECT_NEAR(amplification(h * lambda), 1.0, 1e-9) << degrees;
    EXPECT_LT(amplification(0.999 * h * lambda), 1.0) << degrees;
    EXPECT_GT(amplification(1.001 * h * lambda), 1.0) << degrees;
    narrowest = std::min(narrowest, h * 1000.0);
  }
  // The adaptive rule's h |lambda| <= 2.5 is inside the region in every direction.
  EXPECT_GT(narrowest, kRk4StableStepTimesStiffness);
  EXPECT_NEAR(narrowest, 2.6157, 2e-3);
}

}  // namespace
}  // namespace hydrosteer::model

namespace hydrosteer::analysis {
namespace {

TEST(ReferenceFeasibility, PlantStepFindingCountsTheSpoolsMode) {
  model::PlantParameters p;
  p.valve.dynamics = model::ValveDynamics::kSecondOrder;
  p.valve.natural_frequency_rad_per_s = 1500.0;
  p.valve.damping_ratio = 5.0;
  const auto report = [&](const sim::SimulationSettings& s) {
    FeasibilityReport r =
        assess(p, sim::SineReference{0.02, 1.0, 0.0, 0.0}, sim::Disturbance{}, 2.0);
    assess_plant_step(r, s);
    return r;
  };
  const auto has = [](const FeasibilityReport& r, const std::string& text) {
    return std::any_of(r.findings.begin(), r.findings.end(),
                       [&](const std::string& l) { return l.find(text) != std::string::npos; });
  };
  // The plant line names the spool and its step limit, 2.785 / 14 848 1/s = 0.188 ms.
  const FeasibilityReport adaptive = report(sim::SimulationSettings{});
  EXPECT_TRUE(has(adaptive, "the spool's mode (second order, 1500 rad/s, damping ratio 5) is stiffer"));
  EXPECT_TRUE(has(adaptive, "RK4 is stable for plant steps up to 0.188 ms centred"));
  EXPECT_TRUE(has(adaptive, "ok: plant step: the spool's mode (14848 1/s) needs RK4 steps up to "
                            "0.1876 ms, at least 6 sub-steps"));
  EXPECT_TRUE(adaptive.integration_stable);
  EXPECT_TRUE(adaptive.feasible);
  // Two fixed sub-steps cannot hold it.
  sim::SimulationSettings fixed;
  fixed.adaptive_substeps = false;
  const FeasibilityReport two = report(fixed);
  EXPECT_TRUE(has(two, "FAIL: plant step: the spool's mode"));
  EXPECT_FALSE(two.integration_stable);
  EXPECT_FALSE(two.feasible);
  EXPECT_EQ(two.findings.back(), "conclusion: NOT feasible, see the FAIL lines above");
  fixed.plant_substeps = 6;
  EXPECT_TRUE(report(fixed).integration_stable);
  // The static valve and the Table 1 spool (150 rad/s): no plant-step line, nothing changes.
  for (const auto dynamics : {model::ValveDynamics::kStatic, model::ValveDynamics::kSecondOrder}) {
    model::PlantParameters q;
    q.valve.dynamics = dynamics;
    FeasibilityReport r = assess(q, sim::SineReference{0.02, 1.0, 0.0, 0.0}, sim::Disturbance{}, 2.0);
    const auto before = r.findings;
    assess_plant_step(r, sim::SimulationSettings{});
    EXPECT_EQ(r.findings, before);
    EXPECT_TRUE(r.integration_stable);
  }
}

}  // namespace
}  // namespace hydrosteer::analysis
