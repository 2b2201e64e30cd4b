// sim::Assembly(base, varied), the campaign's per-run assembly: it reuses the base's built
// reference (with its table of r(t_k)) and disturbance when their specs and horizon are
// unchanged, rebuilds them otherwise, and is bit-identical to building the varied scenario
// from scratch either way.

#include <gtest/gtest.h>

#include <cstring>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/cvode/cvode_integrator.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/closed_loop.hpp"

namespace hydrosteer::analysis {
namespace {

bool bit_equal(const TrackingMetrics& a, const TrackingMetrics& b) {
  // Plain data (an int64 and doubles, no padding): equal bytes are equal values, NaN included.
  static_assert(sizeof(TrackingMetrics) == sizeof(std::int64_t) + 12 * sizeof(double));
  return std::memcmp(&a, &b, sizeof a) == 0;
}

bool bit_equal(const RunOutcome& a, const RunOutcome& b) {
  return a.result.status == b.result.status && a.result.ticks_recorded == b.result.ticks_recorded &&
         std::memcmp(a.result.final_state.data(), b.result.final_state.data(),
                     sizeof(double) * model::PlantState::kSize) == 0 &&
         bit_equal(a.metrics.whole_run, b.metrics.whole_run) &&
         bit_equal(a.metrics.after_transient, b.metrics.after_transient);
}

/// The paper's run as a campaign varies it: the controller keeps the nominal design plant.
sim::Scenario campaign_base(PaperExperiment experiment) {
  sim::Scenario s = paper_scenario(experiment);
  s.design_plant = s.plant;
  return s;
}

/// What a robustness campaign varies per run: plant parameters and the noise seed.
sim::Scenario vary_plant(sim::Scenario s) {
  s.plant.load.mass_kg *= 1.13;
  s.plant.fluid.bulk_modulus_Pa *= 0.87;
  s.sensors.seed = 4242;
  return s;
}

TEST(AssemblyReuse, AVariedPlantReusesTheReferenceAndForceAndMatchesAFreshBuildBitForBit) {
  for (const auto experiment : {PaperExperiment::kNoDisturbance, PaperExperiment::kExternalDisturbance}) {
    const sim::Scenario base_scenario = campaign_base(experiment);
    const Experiment base = make_experiment(base_scenario);
    const sim::Scenario varied = vary_plant(base_scenario);

    const sim::Assembly reused(base, varied);
    const Experiment fresh = make_experiment(varied);
    // Reused, not rebuilt: the very table the base built.
    EXPECT_EQ(reused.tabulated_reference().get(), base.tabulated_reference().get());
    ASSERT_TRUE(reused.tabulated_reference()->tabulated());
    EXPECT_NE(fresh.tabulated_reference().get(), base.tabulated_reference().get());

    const RunOutcome a = run(reused);
    const RunOutcome b = run(fresh);
    ASSERT_TRUE(a.result.ok());
    EXPECT_TRUE(bit_equal(a, b)) << scenario_name(experiment);
    // The variation reached the run (otherwise the comparison above proves nothing).
    EXPECT_FALSE(bit_equal(a, run(base))) << scenario_name(experiment);
  }
}

TEST(AssemblyReuse, AVariedReferenceSpecIsRebuilt) {
  const sim::Scenario base_scenario = campaign_base(PaperExperiment::kNoDisturbance);
  const Experiment base = make_experiment(base_scenario);
  sim::Scenario varied = base_scenario;
  std::get<sim::MultiSineSpec>(varied.reference).peak_amplitude_m *= 0.9;
  std::get<sim::MultiSineSpec>(varied.reference).seed = 3;

  const sim::Assembly reused(base, varied);
  EXPECT_NE(reused.tabulated_reference().get(), base.tabulated_reference().get());
  const Experiment fresh = make_experiment(varied);
  for (std::int64_t k = 0; k <= 6000; k += 1000) {
    const auto r = reused.tabulated_reference()->at(k);
    const auto f = fresh.tabulated_reference()->at(k);
    EXPECT_EQ(std::memcmp(&r, &f, sizeof r), 0) << k;
  }
  const RunOutcome a = run(reused);
  EXPECT_TRUE(bit_equal(a, run(fresh)));
  EXPECT_FALSE(bit_equal(a, run(base)));
}

TEST(AssemblyReuse, AVariedForceSpecOrHorizonIsRebuilt) {
  const sim::Scenario base_scenario = campaign_base(PaperExperiment::kExternalDisturbance);
  const Experiment base = make_experiment(base_scenario);

  sim::Scenario new_force = base_scenario;
  std::get<sim::RandomForceSpec>(new_force.disturbance.profile).seed = 99;
  const RunOutcome a = run(sim::Assembly(base, new_force));
  EXPECT_TRUE(bit_equal(a, run(make_experiment(new_force))));
  EXPECT_FALSE(bit_equal(a, run(base)));

  // The multi-sine is scaled over the horizon and the force over its window inside the run:
  // a shorter run rebuilds both.
  sim::Scenario shorter = base_scenario;
  shorter.simulation.duration_s = 4.0;
  const sim::Assembly reused(base, shorter);
  EXPECT_NE(reused.tabulated_reference().get(), base.tabulated_reference().get());
  EXPECT_EQ(reused.tabulated_reference()->periods(), 4000);
  EXPECT_TRUE(bit_equal(run(reused), run(make_experiment(shorter))));
}

TEST(AssemblyReuse, ACsvSpecThatDiffersFromTheBasesIsRefused) {
  sim::Scenario base_scenario = campaign_base(PaperExperiment::kNoDisturbance);
  sim::SampledForce samples{0.0, 1.0e-3, std::vector<double>(6001, 10.0)};
  base_scenario.disturbance.profile = sim::CsvForceSpec{"load.csv", "force_N", 1.0e-3};
  const Experiment base = make_experiment(base_scenario, LoadedInputs{{}, samples, {}});
  // The same spec reuses the base's samples.
  EXPECT_TRUE(bit_equal(run(sim::Assembly(base, vary_plant(base_scenario))),
                        run(make_experiment(vary_plant(base_scenario), {{}, samples, {}}))));
  sim::Scenario other = base_scenario;
  std::get<sim::CsvForceSpec>(other.disturbance.profile).path = "other.csv";
  EXPECT_THROW(sim::Assembly(base, other), std::invalid_argument);
}

TEST(TabulatedReference, TheTableHoldsExactlyWhatEvaluatingAtEachInstantGives) {
  const Experiment experiment = make_experiment(campaign_base(PaperExperiment::kNoDisturbance));
  const auto& table = *experiment.tabulated_reference();
  ASSERT_TRUE(table.tabulated());
  ASSERT_EQ(table.periods(), 6000);
  for (std::int64_t k = 0; k <= table.periods(); ++k) {
    const auto stored = table.at(k);
    const auto evaluated = sim::evaluate(table.reference(), static_cast<double>(k) * 1.0e-3);
    ASSERT_EQ(std::memcmp(&stored, &evaluated, sizeof stored), 0) << k;
  }
  // Beyond the table it evaluates.
  const auto beyond = table.at(6001);
  const auto evaluated = sim::evaluate(table.reference(), 6001 * 1.0e-3);
  EXPECT_EQ(std::memcmp(&beyond, &evaluated, sizeof beyond), 0);
}

TEST(TabulatedReference, ARunFromTheTableEqualsARunEvaluatingPerTick) {
  const Experiment experiment = make_experiment(campaign_base(PaperExperiment::kNoDisturbance));
  sim::Simulator tabulated = experiment.simulator();
  ASSERT_TRUE(tabulated.reference_tabulated());
  const auto& s = experiment.scenario();
  sim::Simulator evaluating(model::Plant(s.plant), experiment.reference(), experiment.disturbance(),
                            s.sensors, s.actuator, s.simulation);
  ASSERT_FALSE(evaluating.reference_tabulated());
  control::AnyController c1 = experiment.controller();
  control::AnyController c2 = experiment.controller();
  MetricsObserver m1;
  MetricsObserver m2;
  const sim::RunResult r1 = sim::run_closed_loop(tabulated, c1, m1);
  const sim::RunResult r2 = sim::run_closed_loop(evaluating, c2, m2);
  ASSERT_TRUE(r1.ok());
  EXPECT_EQ(std::memcmp(r1.final_state.data(), r2.final_state.data(), 6 * sizeof(double)), 0);
  EXPECT_TRUE(bit_equal(m1.result().whole_run, m2.result().whole_run));
  // A table for other instants is not used.
  sim::SimulationSettings other = s.simulation;
  other.duration_s = 3.0;
  const sim::Simulator shorter(model::Plant(s.plant), experiment.tabulated_reference(),
                               experiment.disturbance(), s.sensors, s.actuator, other);
  EXPECT_FALSE(shorter.reference_tabulated());
}

}  // namespace
}  // namespace hydrosteer::analysis
