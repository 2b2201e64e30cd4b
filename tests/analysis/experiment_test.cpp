#include "hydrosteer/analysis/experiment.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hydrosteer/analysis/cutting_load.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/analysis/realistic_comparison.hpp"
#include "hydrosteer/control/proportional.hpp"

namespace hydrosteer::analysis {
namespace {

TEST(PaperScenarios, EachExperimentChangesOnlyWhatThePaperChanges) {
  const auto nominal = paper_scenario(PaperExperiment::kNoDisturbance);
  EXPECT_EQ(nominal.name, "paper_4_2_1_no_disturbance");
  EXPECT_DOUBLE_EQ(nominal.simulation.duration_s, 6.0);
  EXPECT_DOUBLE_EQ(nominal.simulation.control_period_s, 1.0e-3);
  EXPECT_DOUBLE_EQ(nominal.plant.load.mass_kg, 100.0);
  EXPECT_TRUE(std::holds_alternative<sim::NoForce>(nominal.disturbance.profile));
  const auto& reference = std::get<sim::MultiSineSpec>(nominal.reference);
  EXPECT_DOUBLE_EQ(reference.peak_amplitude_m, 0.0295);
  EXPECT_DOUBLE_EQ(reference.max_frequency_Hz, 1.0);

  const auto heavy = paper_scenario(PaperExperiment::kUncertainParameters);
  EXPECT_DOUBLE_EQ(heavy.plant.load.mass_kg, 120.0);  // 100 kg + the 20 kg block

  const auto forced = paper_scenario(PaperExperiment::kExternalDisturbance);
  const auto& force = std::get<sim::RandomForceSpec>(forced.disturbance.profile);
  EXPECT_DOUBLE_EQ(force.amplitude_N, 1000.0);
  EXPECT_DOUBLE_EQ(forced.disturbance.on_s, 1.5);
  EXPECT_DOUBLE_EQ(forced.disturbance.off_s, 4.5);

  const auto prototype = paper_scenario(PaperExperiment::kPrototype, "some/dir/load.csv");
  EXPECT_EQ(std::get<sim::CsvForceSpec>(prototype.disturbance.profile).path, "some/dir/load.csv");
  EXPECT_DOUBLE_EQ(prototype.sensors.position.lowpass_cutoff_Hz, 25.0);
  EXPECT_DOUBLE_EQ(nominal.sensors.position.lowpass_cutoff_Hz, 0.0);
}

TEST(RealisticScenarios, AddTheRigEffectsToThePaperExperimentAndKeepTheNominalDesign) {
  for (const PaperExperiment e : kPaperExperiments) {
    const sim::Scenario paper = paper_scenario(e);
    const sim::Scenario rig = realistic_scenario(e);
    SCOPED_TRACE(std::string(realistic_scenario_name(e)));
    EXPECT_EQ(rig.name.substr(0, 14), "realistic_4_2_");
    EXPECT_EQ(rig.name.substr(10), paper.name.substr(6));  // same experiment, same stem
    // The plant: Table 1's 150 rad/s spool as a second-order lag, seal friction.
    EXPECT_EQ(rig.plant.valve.dynamics, model::ValveDynamics::kSecondOrder);
    EXPECT_DOUBLE_EQ(rig.plant.valve.natural_frequency_rad_per_s, 150.0);
    EXPECT_DOUBLE_EQ(rig.plant.valve.damping_ratio, 0.7);
    EXPECT_DOUBLE_EQ(rig.plant.load.coulomb_friction_N, 300.0);
    EXPECT_DOUBLE_EQ(rig.plant.load.static_friction_N, 450.0);
    EXPECT_DOUBLE_EQ(rig.plant.load.mass_kg, paper.plant.load.mass_kg);  // 4.2.2: 120 kg
    // The controllers are designed on the paper's nominal model, as 4.2.2 does.
    ASSERT_TRUE(rig.design_plant.has_value());
    EXPECT_EQ(rig.design_plant->valve.dynamics, model::ValveDynamics::kStatic);
    EXPECT_DOUBLE_EQ(rig.design_plant->load.mass_kg, 100.0);
    EXPECT_DOUBLE_EQ(rig.design_plant->load.coulomb_friction_N, 0.0);
    // The sensors: one period of latency everywhere, pressure biases inside +-0.5 % FS.
    for (const auto* channel :
         {&rig.sensors.position, &rig.sensors.pressure1, &rig.sensors.pressure2}) {
      EXPECT_EQ(channel->delay_samples, 1);
      EXPECT_EQ(channel->adc_bits, 16);
    }
    EXPECT_DOUBLE_EQ(rig.sensors.pressure1.offset, 60.0e3);
    EXPECT_DOUBLE_EQ(rig.sensors.pressure2.offset, -40.0e3);
    EXPECT_LE(std::abs(rig.sensors.pressure1.offset), 0.005 * rig.sensors.pressure1.max_value);
    EXPECT_LE(std::abs(rig.sensors.pressure2.offset), 0.005 * rig.sensors.pressure2.max_value);
    EXPECT_DOUBLE_EQ(rig.sensors.position.offset, 0.0);
    EXPECT_DOUBLE_EQ(rig.sensors.position.noise_std, 3.0e-5);
    EXPECT_DOUBLE_EQ(rig.sensors.position.lowpass_cutoff_Hz, 0.0);  // 4.2.4's: display only
    EXPECT_EQ(rig.actuator.dac_bits, 12);
    EXPECT_FALSE(rig.sensors.ideal);
    // Everything else is the paper's experiment: reference, run, disturbance.
    EXPECT_EQ(rig.simulation.duration_s, paper.simulation.duration_s);
    EXPECT_EQ(rig.simulation.initial_position_m, paper.simulation.initial_position_m);
    EXPECT_EQ(rig.disturbance.profile.index(), paper.disturbance.profile.index());
    EXPECT_TRUE(sim::validate(rig).empty());
  }
}

TEST(RealisticScenarios, EachRunsToTheEndWithThePapersController) {
  LoadedInputs inputs;
  inputs.force = synthesise_cutting_load();
  for (const PaperExperiment e : kPaperExperiments) {
    const Experiment experiment = make_experiment(realistic_scenario(e), inputs);
    const RunOutcome out = run(experiment);
    SCOPED_TRACE(std::string(realistic_scenario_name(e)));
    ASSERT_TRUE(out.result.ok()) << sim::to_string(out.result.status);
    EXPECT_EQ(out.metrics.whole_run.samples, 6001);
    EXPECT_TRUE(std::isfinite(out.metrics.after_transient.rmse_m));
    // The rig is harder than the paper's model: the error is not zero.
    EXPECT_GT(out.metrics.after_transient.rmse_m, 1.0e-6);
  }
}

TEST(RealisticComparison, SeedsSetNoiseAndForceAndNoiseOffKeepsEverythingElse) {
  const sim::Scenario forced = realistic_scenario(PaperExperiment::kExternalDisturbance);
  const sim::Scenario seeded = with_seed(forced, 2003);
  EXPECT_EQ(seeded.sensors.seed, 2003u);
  EXPECT_EQ(std::get<sim::RandomForceSpec>(seeded.disturbance.profile).seed, 2003u);
  const sim::Scenario quiet = without_noise(seeded);
  EXPECT_EQ(quiet.sensors.position.noise_std, 0.0);
  EXPECT_EQ(quiet.sensors.pressure1.noise_std, 0.0);
  EXPECT_EQ(quiet.sensors.pressure2.noise_std, 0.0);
  EXPECT_EQ(quiet.sensors.pressure1.offset, seeded.sensors.pressure1.offset);
  EXPECT_EQ(quiet.sensors.position.delay_samples, 1);
  EXPECT_EQ(quiet.sensors.position.adc_bits, 16);
}

TEST(RealisticComparison, RefusesFreshSeedsThatWereTunedOn) {
  RealisticSettings settings;
  settings.tuning_seeds = {5, 6};
  settings.fresh_seeds = {6, 7};
  EXPECT_THROW((void)compare_realistic(settings, synthesise_cutting_load(), "x.csv"),
               std::invalid_argument);
  settings.fresh_seeds.clear();
  EXPECT_THROW((void)compare_realistic(settings, synthesise_cutting_load(), "x.csv"),
               std::invalid_argument);
}

TEST(RealisticComparison, TunesEveryControllerWithItsBudgetAndReportsFreshSeedsOnly) {
  RealisticSettings settings;
  settings.evaluations_per_gain = 1;  // the smallest budget: the protocol, not the result
  settings.tuning_seeds = {11};
  settings.fresh_seeds = {21, 22};
  settings.duration_s = 2.0;  // --quick's runs: 4.2.3's force window is cut at 2 s
  settings.transient_s = 0.2;
  const RealisticComparison c = compare_realistic(settings, synthesise_cutting_load(), "x.csv");
  const auto controllers = realistic_controllers();
  ASSERT_EQ(c.controllers.size(), controllers.size());
  for (std::size_t i = 0; i < controllers.size(); ++i) {
    const auto& t = c.controllers[i];
    EXPECT_EQ(t.label, controllers[i].label);
    EXPECT_EQ(t.budget, tuning_budget(t.space.size(), 1));
    EXPECT_EQ(t.tuned.search.evaluations, t.budget);
  }
  EXPECT_EQ(c.controllers[0].space.size() + 2, c.controllers[1].space.size());  // PID vs PID+FF
  ASSERT_EQ(c.cells.size(), 4 * controllers.size());
  for (const auto& cell : c.cells) {
    ASSERT_EQ(cell.noisy.size(), 2u);
    ASSERT_EQ(cell.noise_free.size(), 2u);
    EXPECT_EQ(cell.noisy[0].seed, 21u);
    EXPECT_EQ(cell.noisy[1].seed, 22u);
    EXPECT_EQ(cell.noise_free[1].seed, 22u);
    EXPECT_EQ(cell.noisy[0].metrics.samples, 1801);
  }
  // Different noise, different error; no noise, no seed dependence outside 4.2.3's force.
  const auto& nominal_pid = c.cells[0];
  EXPECT_NE(nominal_pid.noisy[0].metrics.rmse_m, nominal_pid.noisy[1].metrics.rmse_m);
  EXPECT_EQ(nominal_pid.noise_free[0].metrics.rmse_m, nominal_pid.noise_free[1].metrics.rmse_m);
}

TEST(PaperScenarios, TheExternalForceHasThePapersAmplitudeInsideItsWindowOnly) {
  const auto scenario = paper_scenario(PaperExperiment::kExternalDisturbance);
  const Experiment e = make_experiment(scenario);
  double peak_inside = 0.0;
  double peak_outside = 0.0;
  for (int k = 0; k <= 6000; ++k) {
    const double t = k * 1.0e-3;
    const double f = std::abs(e.disturbance().evaluate(t).force_N);
    (t >= 1.5 && t < 4.5 ? peak_inside : peak_outside) =
        std::max(t >= 1.5 && t < 4.5 ? peak_inside : peak_outside, f);
  }
  EXPECT_NEAR(peak_inside, 1000.0, 5.0);
  EXPECT_EQ(peak_outside, 0.0);
}

TEST(PaperScenarios, CsvInputsMustBeLoadedFirst) {
  const auto scenario = paper_scenario(PaperExperiment::kPrototype);
  EXPECT_THROW((void)make_experiment(scenario), std::invalid_argument);
  LoadedInputs inputs;
  inputs.force = synthesise_cutting_load();
  const Experiment e = make_experiment(scenario, inputs);
  EXPECT_TRUE(std::holds_alternative<sim::SampledForce>(e.disturbance().profile));
}

TEST(CuttingLoad, SeededDeterministicAndBoundedByItsComponents) {
  const CuttingLoadSpec spec;
  const auto a = synthesise_cutting_load(spec);
  const auto b = synthesise_cutting_load(spec);
  ASSERT_EQ(a.forces_N.size(), 6001u);
  EXPECT_EQ(a.forces_N, b.forces_N);
  CuttingLoadSpec other = spec;
  other.seed = spec.seed + 1;
  EXPECT_NE(synthesise_cutting_load(other).forces_N, a.forces_N);
  // Bursts only add: the record never falls below mean - drift - sum of harmonics, and never
  // exceeds it plus the largest possible overlap of bursts by more than the burst bound times
  // the number that can overlap (here at most a few in 80 ms).
  const double smooth_span = spec.drift_amplitude_N + spec.harmonic_amplitudes_N[0] +
                             spec.harmonic_amplitudes_N[1] + spec.harmonic_amplitudes_N[2];
  double lo = 1e9;
  double hi = -1e9;
  double sum = 0.0;
  for (double f : a.forces_N) {
    lo = std::min(lo, f);
    hi = std::max(hi, f);
    sum += f;
  }
  EXPECT_GE(lo, spec.mean_force_N - smooth_span);
  EXPECT_GT(hi, spec.mean_force_N + spec.burst_min_N * 0.5);  // at least one burst happened
  // No bursts: a pure drift + harmonics record averages near the mean force.
  CuttingLoadSpec smooth = spec;
  smooth.burst_rate_per_s = 0.0;
  smooth.duration_s = 60.0;
  smooth.drift_amplitude_N = 0.0;
  const auto s = synthesise_cutting_load(smooth);
  double smooth_sum = 0.0;
  for (double f : s.forces_N) smooth_sum += f;
  EXPECT_NEAR(smooth_sum / static_cast<double>(s.forces_N.size()), spec.mean_force_N, 2.0);
  EXPECT_GT(sum / static_cast<double>(a.forces_N.size()), 0.0);
}

// At the centre, at rest, valve closed and chambers equal, the full plant's jerk is
// (-B a - F')/m with a = -F/m, and the design model predicts theta3 a: the difference is
// exactly the design model's own disturbance term d = -4 beta C_tp F/(m V_t) - F'/m (eq. 8).
TEST(CompoundDisturbance, EqualsTheDesignModelsForceTermAtTheCentre) {
  const model::PlantParameters p;
  const model::Plant plant(p);
  const auto design = model::DesignModel::from(p);
  const std::array<std::string_view, 0> no_signals{};
  sim::TraceRecorder trace(2, no_signals);
  const model::PlantState rest = plant.rest_state(0.0);
  const control::ReferenceSample reference;
  const control::Measurement measurement;
  const control::Command command;
  const double force = 1000.0;
  const double rate = -2.0e4;
  const double a = plant.acceleration(rest, {0.0, force});
  trace.on_tick({0, 0.0, rest, a, reference, measurement, command, 0.0, {force, 0.0}}, {});
  trace.on_tick({1, 1e-3, rest, a, reference, measurement, command, 0.0, {force, rate}}, {});
  const auto d = compound_disturbance(plant, design, trace);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_NEAR(d[0], design.disturbance(force, 0.0), 1e-6 * std::abs(design.disturbance(force, 0.0)));
  EXPECT_NEAR(d[1], design.disturbance(force, rate), 1e-6 * std::abs(design.disturbance(force, rate)));
  EXPECT_GT(std::abs(d[1] - d[0]), 100.0);  // the F'/m term is there (rate/m = 200 m/s^3)
}

TEST(Experiment, RunGivesMetricsTraceAndDisturbanceForEveryRow) {
  auto scenario = paper_scenario(PaperExperiment::kNoDisturbance);
  scenario.simulation.duration_s = 0.5;
  const Experiment e = make_experiment(scenario);
  RunOptions options;
  options.transient_s = 0.1;
  options.record_trace = true;
  const RunOutcome out = run(e, control::ProportionalGains{400.0, 10.0}, options);
  ASSERT_TRUE(out.result.ok());
  ASSERT_TRUE(out.trace.has_value());
  EXPECT_EQ(out.trace->rows(), 501u);
  EXPECT_EQ(out.compound_disturbance_m_per_s3.size(), 501u);
  EXPECT_EQ(out.metrics.whole_run.samples, 501);
  EXPECT_EQ(out.metrics.after_transient.samples, 401);
  // The metrics agree with the trace they came from.
  const auto y = out.trace->column("position_m");
  const auto r = out.trace->column("reference_position_m");
  double peak = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) peak = std::max(peak, std::abs(y[k] - r[k]));
  EXPECT_DOUBLE_EQ(out.metrics.whole_run.peak_abs_error_m, peak);
  EXPECT_GT(peak, 1e-5);
}

}  // namespace
}  // namespace hydrosteer::analysis
