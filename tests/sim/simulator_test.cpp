#include "hydrosteer/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "hydrosteer/control/pid.hpp"
#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/cvode/cvode_integrator.hpp"

namespace hydrosteer::sim {
namespace {

TEST(Simulator, RefusesAControllerBuiltForAnotherControlPeriod) {
  const model::Plant plant{model::PlantParameters{}};
  SimulationSettings settings;  // T_c = 1 ms
  settings.duration_s = 0.01;
  Simulator sim(plant, SineReference{}, Disturbance{}, SensorParameters{}, ActuatorParameters{},
                settings);
  control::Pid at_500_Hz(control::PidGains{}, 2.0e-3);
  try {
    (void)sim.run(at_500_Hz);
    FAIL() << "a 2 ms controller ran in a 1 ms loop";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0.002 s"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("simulation.control_period_s = 0.001 s"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(sim.require_control_period(0.5e-3), std::invalid_argument);
  control::Pid at_1_kHz(control::PidGains{}, settings.control_period_s);
  EXPECT_TRUE(sim.run(at_1_kHz).ok());
}

TEST(Simulator, ProportionalLoopTracksASlowSine) {
  const model::Plant plant{model::PlantParameters{}};
  SensorParameters sensors;
  sensors.ideal = true;
  Simulator sim(plant, SineReference{0.01, 0.5, 0.0, 0.0}, Disturbance{}, sensors,
                ActuatorParameters{}, SimulationSettings{});
  control::Proportional controller({400.0, 10.0}, 1.0e-3);
  struct MaxError {
    double value = 0.0;
    void on_tick(const TickRecord& r, std::span<const double>) noexcept {
      if (r.time_s > 0.5) value = std::max(value, std::abs(r.reference.position_m - r.state.position()));
    }
  } observer;
  const RunResult result = sim.run(controller, observer);
  ASSERT_TRUE(result.ok()) << to_string(result.status);
  EXPECT_EQ(result.ticks_recorded, 6001);
  // A proportional valve loop is first order with velocity gain K = k_p * K_v sqrt(p_s) / A
  // (no-load): its error amplitude on a sine is A w / sqrt(w^2 + K^2).
  const auto& p = plant.parameters();
  const double kv = p.valve.discharge_coefficient * p.valve.area_gradient_m *
                    (p.valve.max_spool_travel_m / p.valve.max_control_voltage_V) /
                    std::sqrt(p.fluid.density_kg_per_m3);
  const double loop_gain = 400.0 * kv * std::sqrt(p.fluid.supply_pressure_Pa) / p.cylinder.piston_area_m2;
  const double w = 2.0 * 3.141592653589793 * 0.5;
  const double predicted = 0.01 * w / std::sqrt(w * w + loop_gain * loop_gain);
  EXPECT_NEAR(observer.value / predicted, 1.0, 0.05);
}

}  // namespace
}  // namespace hydrosteer::sim

namespace hydrosteer::sim {
namespace {

/// Full opening held for 0.6 s from the centre: the piston runs onto the +stroke/2 stop at
/// about 0.3 s and stays there with the valve open, where a drained chamber's laminar edge makes
/// the pressure dynamics stiff (docs/model.md, "Integration step").
model::PlantState drive_onto_stop(Simulator& sim, int* largest_substeps) {
  model::PlantState x = sim.plant().rest_state();
  for (std::int64_t k = 0; k < 600; ++k) {
    if (largest_substeps != nullptr) {
      *largest_substeps = std::max(*largest_substeps, sim.substeps_for(x, 10.0));
    }
    EXPECT_TRUE(sim.advance_plant(x, k, 10.0));
  }
  return x;
}

TEST(Simulator, AdaptiveSubstepsKeepTheStalledPistonOnTheReferenceSolution) {
  const model::Plant plant{model::PlantParameters{}};
  const auto make = [&](PlantIntegrator integrator, bool adaptive) {
    SimulationSettings s;
    s.integrator = integrator;
    s.adaptive_substeps = adaptive;
    return Simulator(plant, SineReference{}, Disturbance{}, SensorParameters{},
                     ActuatorParameters{}, s, &cvode::make_integrator);
  };
  Simulator reference = make(PlantIntegrator::kCvode, false);
  Simulator adaptive = make(PlantIntegrator::kRk4, true);
  Simulator fixed = make(PlantIntegrator::kRk4, false);
  int largest = 0;
  const auto x_ref = drive_onto_stop(reference, nullptr);
  const auto x_adaptive = drive_onto_stop(adaptive, &largest);
  const auto x_fixed = drive_onto_stop(fixed, nullptr);
  ASSERT_GT(x_ref.position(), 0.5 * plant.parameters().cylinder.stroke_m);  // on the stop
  // At the stop the adaptive rule raises the sub-steps well above the minimum of 2 ...
  EXPECT_GE(largest, 10);
  EXPECT_LE(largest, SimulationSettings{}.max_plant_substeps);
  // ... and the drained chamber's pressure stays on the CVODE solution, which a fixed 2
  // sub-steps miss by hundreds of kPa (a spurious RK4 fixed point).
  EXPECT_LT(std::abs(x_adaptive.pressure2() - x_ref.pressure2()), 10.0e3);
  EXPECT_GT(std::abs(x_fixed.pressure2() - x_ref.pressure2()), 100.0e3);
}

TEST(Simulator, AdaptiveSubstepsStayAtTheMinimumForACentredPiston) {
  const model::Plant plant{model::PlantParameters{}};
  Simulator sim(plant, SineReference{}, Disturbance{}, SensorParameters{}, ActuatorParameters{},
                SimulationSettings{});
  const model::PlantState centred = plant.rest_state();
  for (double voltage : {-10.0, -1.0, 0.0, 1.0, 10.0}) {
    EXPECT_EQ(sim.substeps_for(centred, voltage), SimulationSettings{}.plant_substeps);
  }
}

}  // namespace
}  // namespace hydrosteer::sim

namespace hydrosteer::sim {
namespace {

/// Position after 0.3 s with the valve closed and a 1000 N force on [0.05 s, 0.25 s): the
/// window opens and closes exactly on step boundaries, as the paper's 1.5 s / 4.5 s window does.
double position_under_force_window(PlantIntegrator integrator, int substeps) {
  const model::Plant plant{model::PlantParameters{}};
  Disturbance window;
  window.profile = ConstantForce{1000.0};
  window.on_s = 0.05;
  window.off_s = 0.25;
  SimulationSettings s;
  s.integrator = integrator;
  s.plant_substeps = substeps;
  s.adaptive_substeps = false;
  Simulator sim(plant, SineReference{}, window, SensorParameters{}, ActuatorParameters{}, s,
                &cvode::make_integrator);
  model::PlantState x = plant.rest_state();
  for (std::int64_t k = 0; k < 300; ++k) EXPECT_TRUE(sim.advance_plant(x, k, 0.0));
  return x.position();
}

TEST(Simulator, ForceWindowOnStepBoundariesKeepsRk4FourthOrder) {
  const double reference = position_under_force_window(PlantIntegrator::kCvode, 1);
  const auto error = [&](int substeps) {
    return std::abs(position_under_force_window(PlantIntegrator::kRk4, substeps) - reference);
  };
  const double e2 = error(2);
  const double e4 = error(4);
  const double e8 = error(8);
  std::printf("force window: |x - x_cvode| = %.3g m (2 sub-steps), %.3g m (4), %.3g m (8)\n", e2,
              e4, e8);
  // If the last RK4 stage of the step that ends at on_s already saw the force, the error would
  // be first order in h (ratio about 2 per halving); with the left limit it is fourth order
  // (ratio about 16; 2 sub-steps, h omega_h = 0.38, is at the edge of the asymptotic range).
  EXPECT_GT(e2 / e4, 8.0);
  EXPECT_GT(e4 / e8, 8.0);
  EXPECT_LT(e2, 1.0e-7);
}

TEST(Disturbance, LeftLimitIsOffAtTheOpeningAndOnAtTheClosingInstant) {
  Disturbance window;
  window.profile = ConstantForce{500.0};
  window.on_s = 1.5;
  window.off_s = 4.5;
  EXPECT_EQ(window.evaluate(1.5).force_N, 500.0);
  EXPECT_EQ(window.evaluate_left(1.5).force_N, 0.0);
  EXPECT_EQ(window.evaluate(4.5).force_N, 0.0);
  EXPECT_EQ(window.evaluate_left(4.5).force_N, 500.0);
  EXPECT_EQ(window.evaluate_in_step(1.5, 1.499).force_N, 0.0);  // stage at a step's end
  EXPECT_EQ(window.evaluate_in_step(1.5, 1.5).force_N, 500.0);  // stage at a step's start
}

}  // namespace
}  // namespace hydrosteer::sim

namespace hydrosteer::sim {
namespace {

/// Positions of a 0.3 s proportional loop on a sine with a force window (CVODE sees both the
/// plant and the disturbance in every right-hand-side call).
struct PositionRecorder {
  std::vector<double> position_m;
  void on_tick(const TickRecord& r, std::span<const double>) noexcept {
    position_m.push_back(r.state.position());
  }
};

std::unique_ptr<Simulator> make_cvode_simulator() {
  Disturbance window;
  window.profile = ConstantForce{1000.0};
  window.on_s = 0.1;
  window.off_s = 0.2;
  SimulationSettings s;
  s.duration_s = 0.3;
  s.integrator = PlantIntegrator::kCvode;
  SensorParameters sensors;
  sensors.ideal = true;
  return std::make_unique<Simulator>(model::Plant{model::PlantParameters{}},
                                     SineReference{0.01, 2.0, 0.0, 0.0}, window, sensors,
                                     ActuatorParameters{}, s, &cvode::make_integrator);
}

std::vector<double> run_positions(Simulator& simulator) {
  control::Proportional controller({400.0, 10.0}, simulator.settings().control_period_s);
  PositionRecorder recorder;
  EXPECT_TRUE(simulator.run(controller, recorder).ok());
  return recorder.position_m;
}

// Until the reference integrator was handed the plant on every call, CVODE kept pointers into
// the Simulator it was built in: a moved simulator integrated the freed original's plant and
// force (heap-use-after-free under ASan, garbage otherwise).
TEST(Simulator, AMovedCvodeSimulatorIntegratesItsOwnPlant) {
  const std::vector<double> expected = run_positions(*make_cvode_simulator());
  ASSERT_EQ(expected.size(), 301u);

  auto source = make_cvode_simulator();
  Simulator moved(std::move(*source));
  source.reset();  // the original's plant and disturbance are gone
  EXPECT_EQ(run_positions(moved), expected);

  // Move assignment over a simulator of another plant: the target then runs the moved one's.
  model::PlantParameters heavy;
  heavy.load.mass_kg *= 2.0;
  Simulator assigned(model::Plant{heavy}, SineReference{}, Disturbance{}, SensorParameters{},
                     ActuatorParameters{}, SimulationSettings{});
  auto second = make_cvode_simulator();
  assigned = std::move(*second);
  second.reset();
  EXPECT_EQ(run_positions(assigned), expected);
}

TEST(Simulator, CvodeWithoutAReferenceIntegratorIsRefusedAtConstruction) {
  SimulationSettings s;
  s.integrator = PlantIntegrator::kCvode;
  try {
    Simulator simulator(model::Plant{model::PlantParameters{}}, SineReference{}, Disturbance{},
                        SensorParameters{}, ActuatorParameters{}, s);
    FAIL() << "constructed a CVODE simulator without CVODE";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("simulation.integrator = 'cvode'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace hydrosteer::sim

// --- one rule set for a run's settings: the constructor and the scenario's validate ---------

#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::sim {
namespace {

/// What the Simulator's constructor throws for `scenario`'s settings, or "" if it builds.
std::string constructor_refusal(const Scenario& scenario) {
  try {
    const model::Plant plant{scenario.plant};
    Simulator simulator(plant, SineReference{}, Disturbance{}, scenario.sensors, scenario.actuator,
                        scenario.simulation);
    return {};
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
}

TEST(Simulator, RefusesWhatTheScenarioRulesRefuseWithTheSameWords) {
  struct Case {
    void (*set)(Scenario&);
    const char* key;
  };
  const Case cases[] = {
      // The table's bound (1e6 s): the constructor used to take any finite duration.
      {[](Scenario& s) { s.simulation.duration_s = 2.0e6; }, "simulation.duration_s"},
      {[](Scenario& s) { s.simulation.duration_s = 1.0005; }, "simulation.duration_s"},
      {[](Scenario& s) { s.simulation.duration_s = 1.0e-4; }, "simulation.duration_s"},
      {[](Scenario& s) {
         s.simulation.duration_s = 1.0e6;
         s.simulation.control_period_s = 1.0e-12;
       },
       "simulation.control_period_s"},
      {[](Scenario& s) { s.simulation.plant_substeps = 0; }, "simulation.plant_substeps"},
      {[](Scenario& s) {
         s.simulation.plant_substeps = 8;
         s.simulation.max_plant_substeps = 4;
       },
       "simulation.max_plant_substeps"},
      {[](Scenario& s) { s.simulation.max_plant_substeps = 20000; },
       "simulation.max_plant_substeps"},
      {[](Scenario& s) { s.actuator.min_voltage_V = s.actuator.max_voltage_V; },
       "actuator.max_voltage_V"},
      {[](Scenario& s) { s.actuator.dac_bits = 40; }, "actuator.dac_bits"},
  };
  for (const auto& c : cases) {
    Scenario scenario;
    c.set(scenario);
    const auto errors = validate(scenario);
    ASSERT_FALSE(errors.empty()) << c.key;
    EXPECT_EQ(errors.front().key, c.key);
    EXPECT_EQ(constructor_refusal(scenario), errors.front().key + ": " + errors.front().message);
  }
  EXPECT_EQ(constructor_refusal(Scenario{}), "");
  EXPECT_TRUE(validate(Scenario{}).empty());
}

TEST(Simulator, WholePeriodsIsTheOneCountOfControlPeriods) {
  EXPECT_EQ(whole_periods(6.0, 1.0e-3), 6000);
  EXPECT_EQ(whole_periods(0.1 + 0.2, 0.1), 3);  // 3.0000000000000004 periods: whole to 1e-6
  EXPECT_FALSE(whole_periods(1.0005, 1.0e-3));
  EXPECT_FALSE(whole_periods(1.0e-4, 1.0e-3));  // not one period
  EXPECT_FALSE(whole_periods(1.0e6, 1.0e-12));  // beyond 2^53 periods
  EXPECT_FALSE(whole_periods(std::nan(""), 1.0e-3));
}

}  // namespace
}  // namespace hydrosteer::sim

// Issue 22 item 13: an overdamped fast spool (zeta 5 at 1500 rad/s, a pole at -14 848 1/s)
// went NaN with the default 2 sub-steps (h lambda = 7.4, beyond RK4's 2.785).
namespace hydrosteer::sim {
namespace {

TEST(Simulator, AdaptiveSubstepsResolveAStronglyDampedFastSpool) {
  model::PlantParameters p;
  p.valve.dynamics = model::ValveDynamics::kSecondOrder;
  p.valve.natural_frequency_rad_per_s = 1500.0;
  p.valve.damping_ratio = 5.0;
  const model::Plant plant{p};
  SensorParameters sensors;
  sensors.ideal = true;
  const auto run = [&](bool adaptive, int substeps, std::vector<double>* positions) {
    SimulationSettings s;
    s.duration_s = 0.5;
    s.adaptive_substeps = adaptive;
    s.plant_substeps = substeps;
    Simulator sim(plant, SineReference{0.01, 2.0, 0.0, 0.0}, Disturbance{}, sensors,
                  ActuatorParameters{}, s);
    EXPECT_EQ(sim.substeps_for(plant.rest_state(), 0.0), adaptive ? 6 : substeps);
    control::Proportional controller({400.0, 10.0}, s.control_period_s);
    struct Positions {
      std::vector<double>* out;
      void on_tick(const TickRecord& r, std::span<const double>) noexcept {
        if (out != nullptr && out->size() < out->capacity()) out->push_back(r.state.position());
      }
    } observer{positions};
    return sim.run(controller, observer);
  };
  std::vector<double> adaptive, fine;
  adaptive.reserve(501);
  fine.reserve(501);
  const RunResult result = run(true, 2, &adaptive);
  ASSERT_TRUE(result.ok()) << to_string(result.status);  // NaN at 2 fixed sub-steps before
  ASSERT_TRUE(run(false, 40, &fine).ok());                // h lambda = 0.37: the reference
  ASSERT_EQ(adaptive.size(), fine.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < fine.size(); ++i) worst = std::max(worst, std::abs(adaptive[i] - fine[i]));
  std::printf("spool zeta 5 at 1500 rad/s: adaptive vs 40 fixed sub-steps %.3g m\n", worst);
  EXPECT_LT(worst, 1.0e-7);
  // Without the rule, 2 sub-steps diverge.
  EXPECT_FALSE(run(false, 2, nullptr).ok());
}

}  // namespace
}  // namespace hydrosteer::sim
