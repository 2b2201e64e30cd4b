// One run path: `hydrosteer simulate` on a shipped scenario file and the reproduction's run of
// the same experiment (analysis::run on the built-in scenario, what `hydrosteer reproduce`
// does) give bit-identical traces, for every shipped file and every controller; and the
// controller is designed on the plant the scenario states ([controller.design_plant]).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "hydrosteer/analysis/cutting_load.hpp"
#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/analysis/reproduction.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/csv_reader.hpp"
#include "hydrosteer/app/scenario_runner.hpp"
#include "hydrosteer/app/simulate.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::app {
namespace {

std::filesystem::path scenarios_dir() { return testing::source_dir() / "scenarios"; }

/// The scenario `reproduce` builds for a shipped file's stem (the built-in paper or realistic
/// scenario with the synthesised cutting load), or the built-in of that name.
analysis::Experiment reproduction_experiment(const std::string& stem) {
  for (const auto e : analysis::kPaperExperiments) {
    const bool realistic = analysis::realistic_scenario_name(e) == stem;
    if (analysis::scenario_name(e) != stem && !realistic) continue;
    sim::LoadedInputs inputs;
    if (e == analysis::PaperExperiment::kPrototype) {
      inputs.force = analysis::synthesise_cutting_load();
    }
    const std::string csv = (scenarios_dir() / analysis::kCuttingLoadFileName).string();
    return analysis::make_experiment(
        realistic ? analysis::realistic_scenario(e, csv) : analysis::paper_scenario(e, csv),
        inputs);
  }
  return analysis::make_experiment(io::builtin_scenario(stem));
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(OneRunPath, SimulateAndTheReproductionGiveBitIdenticalTracesForEveryFileAndController) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(scenarios_dir())) {
    if (entry.path().extension() == ".toml") files.push_back(entry.path());
  }
  ASSERT_EQ(files.size(), 11u) << "nominal, open_loop, the four paper scenarios, their four "
                                  "realistic versions and the base of the uncertainty set U";
  for (const auto& file : files) {
    const std::string stem = file.stem().string();
    const analysis::Experiment experiment = reproduction_experiment(stem);
    for (const auto type : control::controller_type_names()) {
      SCOPED_TRACE(stem + " / " + std::string(type));
      testing::TempDir dir;
      const testing::SimulateOutcome report = testing::simulate_all(testing::simulate_request(file.string(), dir.path(), std::string(type)));
      ASSERT_EQ(report.exit_code, 0) << report.text;
      const io::CsvTable simulated = io::read_csv(dir.path() / "trace.csv");

      sim::Scenario with_type = experiment.scenario();
      io::override_controller(with_type, type);
      analysis::RunOptions traced;
      traced.record_trace = true;
      const analysis::RunOutcome reproduced =
          analysis::run(experiment, with_type.controller, traced);
      ASSERT_TRUE(reproduced.trace);
      const auto& trace = *reproduced.trace;
      ASSERT_EQ(simulated.header, trace.column_names());
      std::size_t differing = 0;
      for (std::size_t c = 0; c < simulated.header.size(); ++c) {
        const auto column = trace.column(c);
        ASSERT_EQ(simulated.columns[c].size(), column.size());
        for (std::size_t k = 0; k < column.size(); ++k) {
          if (!same_bits(simulated.columns[c][k], column[k])) ++differing;
        }
      }
      EXPECT_EQ(differing, 0u);
    }
  }
}

/// 4.2.2 as shipped: the paper's ABSMC-DO gains on the aligned, ideal-sensor rig (the
/// sensitivity study's baseline). The controller is designed on the nominal 100 kg plant.
TEST(OneRunPath, TheShipped422FileDesignsTheControllerOnTheNominalPlant) {
  sim::LoadedInputs inputs;
  sim::Scenario scenario =
      io::load_scenario(scenarios_dir() / "paper_4_2_2_uncertain_parameters.toml", &inputs);
  ASSERT_TRUE(scenario.design_plant.has_value());
  EXPECT_EQ(scenario.plant.load.mass_kg, 120.0);
  EXPECT_EQ(scenario.design_plant->load.mass_kg, 100.0);
  control::ControllerConfig config = control::AbsmcDoGains{};  // the paper's gains
  analysis::idealise(scenario, config);
  scenario.controller = config;

  const analysis::RunOutcome outcome = run_scenario(scenario, inputs);
  // The same run with a controller built by hand on the nominal plant.
  const analysis::Experiment experiment(scenario, inputs);
  control::AbsmcDo nominal(std::get<control::AbsmcDoGains>(config), analysis::paper_nominal_plant(),
                           scenario.simulation.control_period_s);
  analysis::RunOptions traced;
  traced.record_trace = true;
  const analysis::RunOutcome by_hand = analysis::run_controller(experiment, nominal, traced);
  // ... and designed on the true 120 kg plant, as `simulate` did before the design plant was
  // part of the scenario.
  sim::Scenario on_truth = scenario;
  on_truth.design_plant.reset();
  const analysis::RunOutcome heavy = run_scenario(on_truth, inputs);

  const std::string signal = "controller_input_gain_m_per_s3_V";
  const auto a = outcome.trace->column(signal);
  const auto b = by_hand.trace->column(signal);
  const auto c = heavy.trace->column(signal);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin()));
  EXPECT_FALSE(std::equal(a.begin(), a.end(), c.begin()));
  EXPECT_EQ(outcome.metrics.whole_run.rmse_m, by_hand.metrics.whole_run.rmse_m);
  EXPECT_NE(outcome.metrics.whole_run.rmse_m, heavy.metrics.whole_run.rmse_m);
}

}  // namespace
}  // namespace hydrosteer::app
