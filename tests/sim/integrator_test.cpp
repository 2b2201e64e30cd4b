// Accuracy of the plant integrators: RK4 and Euler convergence orders, the CVODE reference,
// the default plant step against CVODE on a closed loop, and the RK4 stability limit set by
// the laminar region of the valve (docs/model.md, "Integration step").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/model/feasibility.hpp"
#include "hydrosteer/model/plant.hpp"
#include "hydrosteer/cvode/cvode_integrator.hpp"
#include "hydrosteer/sim/integrators.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::sim {
namespace {

using model::PlantInput;
using model::PlantState;

/// Smooth open-loop run: 3 V step from rest, 20 ms (the hydraulic ringing at 122 Hz is in it).
/// No edge comes near its laminar region and no bound is touched, so the right-hand side is
/// smooth along the trajectory and the integrators show their nominal orders.
constexpr double kSmoothHorizon_s = 0.02;
constexpr double kSmoothVoltage_V = 3.0;

template <class Step>
PlantState integrate_fixed(const model::Plant& plant, int steps, Step step) {
  const PlantInput input{kSmoothVoltage_V, 0.0};
  const auto rate = [&](double, const PlantState& x) { return plant.derivative(x, input); };
  PlantState x = plant.rest_state(0.0);
  plant.constrain(x, input);
  const double h = kSmoothHorizon_s / steps;
  for (int i = 0; i < steps; ++i) x = step(rate, static_cast<double>(i) * h, x, h);
  return x;
}

/// Error of position (m) and velocity (scaled by the 20 ms horizon to metres) at the end.
double state_error(const PlantState& a, const PlantState& b) {
  return std::max(std::abs(a.position() - b.position()),
                  kSmoothHorizon_s * std::abs(a.velocity() - b.velocity()));
}

TEST(Integrators, Rk4ConvergesWithOrderFourOnThePlant) {
  const model::Plant plant{model::PlantParameters{}};
  const auto rk4 = [](const auto& f, double t, const PlantState& x, double h) {
    return rk4_step(f, t, x, h);
  };
  const PlantState reference = integrate_fixed(plant, 12800, rk4);
  std::vector<double> errors;
  // h = 0.1, 0.05, 0.025 ms (h omega_h = 0.08 .. 0.02: the asymptotic range; at 0.4 ms the
  // observed ratio is still 4.5).
  for (int steps : {200, 400, 800}) errors.push_back(state_error(integrate_fixed(plant, steps, rk4), reference));
  for (std::size_t i = 1; i < errors.size(); ++i) {
    const double order = std::log2(errors[i - 1] / errors[i]);
    std::printf("RK4 step halving %zu: error %.3g -> %.3g m, order %.2f\n", i, errors[i - 1],
                errors[i], order);
    EXPECT_NEAR(order, 4.0, 0.25);
  }
}

TEST(Integrators, EulerConvergesWithOrderOne) {
  const model::Plant plant{model::PlantParameters{}};
  const auto rk4 = [](const auto& f, double t, const PlantState& x, double h) {
    return rk4_step(f, t, x, h);
  };
  const auto euler = [](const auto& f, double t, const PlantState& x, double h) {
    return euler_step(f, t, x, h);
  };
  const PlantState reference = integrate_fixed(plant, 12800, rk4);
  // Euler is only stable here for h < 2 zeta / omega_h ~ 0.1 ms (lightly damped 765 rad/s
  // mode), so its steps start at 10 us.
  std::vector<double> errors;
  for (int steps : {2000, 4000, 8000}) errors.push_back(state_error(integrate_fixed(plant, steps, euler), reference));
  for (std::size_t i = 1; i < errors.size(); ++i) {
    const double order = std::log2(errors[i - 1] / errors[i]);
    std::printf("Euler step halving %zu: error %.3g -> %.3g m, order %.2f\n", i, errors[i - 1],
                errors[i], order);
    EXPECT_NEAR(order, 1.0, 0.15);
  }
}

TEST(Integrators, CvodeReferenceMatchesConvergedRk4AndItsErrorFollowsTheTolerance) {
  const model::Plant plant{model::PlantParameters{}};
  const auto rk4 = [](const auto& f, double t, const PlantState& x, double h) {
    return rk4_step(f, t, x, h);
  };
  const PlantState reference = integrate_fixed(plant, 12800, rk4);  // error ~1e-15 m
  const Disturbance none;
  const auto cvode_at = [&](double rtol) {
    cvode::CvodeIntegrator cvode(rtol, 1.0);
    PlantState x = plant.rest_state(0.0);
    plant.constrain(x, PlantInput{kSmoothVoltage_V, 0.0});
    EXPECT_TRUE(cvode.advance(plant, none, x, 0.0, kSmoothHorizon_s, kSmoothVoltage_V));
    return x;
  };
  const double tight = state_error(cvode_at(1.0e-10), reference);
  const double loose = state_error(cvode_at(1.0e-5), reference);
  std::printf("CVODE error at rtol 1e-10: %.3g m, at rtol 1e-5: %.3g m\n", tight, loose);
  EXPECT_LT(tight, 1.0e-10);
  EXPECT_GT(loose, 10.0 * tight);  // the tolerance is what sets the accuracy
}

struct Trace {
  std::vector<double> position_m;
  void on_tick(const TickRecord& r, std::span<const double>) noexcept {
    position_m.push_back(r.state.position());
  }
};

/// The accuracy case: 6 s closed loop, proportional controller, 20 mm 1 Hz sine,
/// ideal sensors and D/A (a quantiser would turn nanometre differences into LSB jumps).
Trace closed_loop(PlantIntegrator integrator, int substeps, double rtol) {
  const model::Plant plant{model::PlantParameters{}};
  SensorParameters sensors;
  sensors.ideal = true;
  ActuatorParameters actuator;
  actuator.dac_bits = 0;
  SimulationSettings settings;
  settings.integrator = integrator;
  settings.plant_substeps = substeps;
  settings.adaptive_substeps = false;  // measure the fixed sub-step count named in the output
  settings.reference_relative_tolerance = rtol;
  Simulator simulator(plant, SineReference{0.02, 1.0, 0.0, 0.0}, Disturbance{}, sensors, actuator,
                      settings, &cvode::make_integrator);
  control::Proportional controller({400.0, 10.0}, 1.0e-3);
  Trace trace;
  const RunResult result = simulator.run(controller, trace);
  EXPECT_TRUE(result.ok()) << to_string(result.status);
  return trace;
}

double max_difference(const Trace& a, const Trace& b) {
  EXPECT_EQ(a.position_m.size(), b.position_m.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < std::min(a.position_m.size(), b.position_m.size()); ++i) {
    worst = std::max(worst, std::abs(a.position_m[i] - b.position_m[i]));
  }
  return worst;
}

TEST(Integrators, DefaultPlantStepKeepsClosedLoopPositionWithinOneMicrometreOfCvode) {
  const Trace reference = closed_loop(PlantIntegrator::kCvode, 1, 1.0e-9);
  // The reference's own error: it moves by < 1 nm when its tolerance is loosened 10x.
  const double self = max_difference(reference, closed_loop(PlantIntegrator::kCvode, 1, 1.0e-8));
  std::printf("CVODE rtol 1e-8 vs 1e-9: %.3g m\n", self);
  EXPECT_LT(self, 1.0e-9);
  const int default_substeps = SimulationSettings{}.plant_substeps;
  double default_error = 0.0;
  for (int n : {1, 2, 4}) {
    // RK4 reads no tolerance: it keeps the settings' default (a valid value, as every run's).
    const double error = max_difference(
        closed_loop(PlantIntegrator::kRk4, n, SimulationSettings{}.reference_relative_tolerance),
        reference);
    std::printf("RK4 with %d sub-steps (h = %.3g ms): max |x - x_cvode| = %.3g m over 6 s\n", n,
                1.0 / n, error);
    if (n == default_substeps) default_error = error;
    EXPECT_LT(error, 1.0e-6);
  }
  EXPECT_GT(default_error, 0.0);
  // Margin: the default sits at least 20x below the 1 um requirement.
  EXPECT_LT(default_error, 0.05e-6);
}

/// Chamber pressure history of chamber `which` (1 or 2) at each control instant, with the
/// valve held at `voltage` from `start`.
std::vector<double> pressure_history(const model::PlantParameters& parameters, int substeps,
                                     PlantState start, double voltage, int ticks, int which,
                                     PlantIntegrator integrator = PlantIntegrator::kRk4) {
  const model::Plant plant(parameters);
  SensorParameters sensors;
  sensors.ideal = true;
  SimulationSettings settings;
  settings.plant_substeps = substeps;
  settings.adaptive_substeps = false;  // these tests show the fixed-step stability limits
  settings.integrator = integrator;
  Simulator simulator(plant, SineReference{}, Disturbance{}, sensors, ActuatorParameters{}, settings,
                      &cvode::make_integrator);
  std::vector<double> history;
  for (int k = 0; k < ticks; ++k) {
    EXPECT_TRUE(simulator.advance_plant(start, k, voltage));
    history.push_back(which == 1 ? start.pressure1() : start.pressure2());
  }
  return history;
}

TEST(Integrators, Rk4StabilityLimitOfTheLaminarRegionAtTheCentredVolume) {
  // Valve fully open, both edges near zero drop (p_1 -> p_s, p_2 -> 0): the stiffest state of
  // the plant. The piston is held by a huge mass so only the pressure dynamics act. Their
  // eigenvalue is 3183 1/s (model::assess_plant), so RK4 is stable for h <= 0.875 ms:
  // one sub-step per 1 ms period (h lambda = 3.18) is unstable, two (1.59) are stable.
  model::PlantParameters p;
  p.load.mass_kg = 1.0e9;
  const model::PlantCapability c = model::assess_plant(p);
  EXPECT_GT(1.0e-3, c.rk4_max_step_centred_s);
  EXPECT_LT(0.5e-3, c.rk4_max_step_centred_s);
  PlantState start = model::Plant(p).rest_state(0.0);
  start.pressure1() = p.fluid.supply_pressure_Pa - 0.5e5;
  start.pressure2() = 0.5e5;
  // Beyond the limit RK4's amplification R(h lambda) is real and > 1 (R(-3.18) = 1.78): the
  // error does not alternate, it grows until the flow law's falling slope stops it, and the
  // step settles on a spurious fixed point away from the true equilibrium.
  const auto one = pressure_history(p, 1, start, 10.0, 60, 1);
  const auto two = pressure_history(p, 2, start, 10.0, 60, 1);
  const auto cvode = pressure_history(p, 1, start, 10.0, 60, 1, PlantIntegrator::kCvode);
  std::printf("laminar, centred: p_s - p1 CVODE %.4g Pa, 2 sub-steps %.4g Pa, 1 sub-step %.4g Pa\n",
              p.fluid.supply_pressure_Pa - cvode.back(), p.fluid.supply_pressure_Pa - two.back(),
              p.fluid.supply_pressure_Pa - one.back());
  EXPECT_NEAR(two.back(), cvode.back(), 1.0);
  EXPECT_GT(std::abs(one.back() - cvode.back()), 1.0e4);
}

TEST(Integrators, StallOnAnEndStopNeedsAStepBelowTheDeadVolumeLimit) {
  // Valve fully open towards the lower stop with the piston on it: chamber 1 is reduced to its
  // dead volume (22 cm^3) and drains to tank through an edge at zero drop: eigenvalue
  // 4.5e4 1/s, RK4 needs h <= 62 us, i.e. >= 17 sub-steps at 1 kHz. With 20 sub-steps the
  // drained pressure settles where CVODE puts it (2.1 kPa); with 8 it settles on a spurious
  // fixed point (about 0.14 MPa), 2 sub-steps give about 1.3 MPa.
  const model::PlantParameters p;
  const model::PlantCapability c = model::assess_plant(p);
  EXPECT_LT(1.0e-3 / 20.0, c.rk4_max_step_at_end_stop_s);
  EXPECT_GT(1.0e-3 / 8.0, c.rk4_max_step_at_end_stop_s);
  const PlantState start = model::Plant(p).rest_state(-0.06);
  const auto fine = pressure_history(p, 20, start, -10.0, 400, 1);
  const auto coarse = pressure_history(p, 8, start, -10.0, 400, 1);
  const auto cvode = pressure_history(p, 1, start, -10.0, 400, 1, PlantIntegrator::kCvode);
  std::printf("stall on the stop: p1 CVODE %.4g Pa, 20 sub-steps %.4g Pa, 8 sub-steps %.4g Pa\n",
              cvode.back(), fine.back(), coarse.back());
  EXPECT_NEAR(fine.back(), cvode.back(), 10.0);
  EXPECT_GT(std::abs(coarse.back() - cvode.back()), 5.0e4);
}

}  // namespace
}  // namespace hydrosteer::sim
