// The tune pipeline on the user's own scenario and controller (issue 24 item 5): any law,
// ARC-LESO included, tuned on a scenario file; refusals before any run.
#include "hydrosteer/app/tune.hpp"

#include <fstream>
#include <variant>

#include <gtest/gtest.h>

#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/control/arc_leso.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/gains_file.hpp"
#include "hydrosteer/io/scenario_toml.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::app {
namespace {

/// The realistic 4.2.1 rig (second-order spool, one period of latency, noise), 1 s long, with
/// a PID in its [controller] table: the tuning must swap in the asked law.
std::filesystem::path short_realistic_file(const std::filesystem::path& dir) {
  sim::Scenario s = analysis::realistic_scenario(analysis::PaperExperiment::kNoDisturbance);
  s.simulation.duration_s = 1.0;
  s.controller = control::PidGains{};
  const auto file = dir / "short_realistic.toml";
  std::ofstream out(file);
  out << io::scenario_to_toml(s);
  return file;
}

TEST(Tune, ArcLesoOnTheUsersOwnScenarioFile) {
  testing::TempDir dir;
  TuneRequest request;
  request.config = short_realistic_file(dir.path()).string();
  request.controller = "arc-leso";
  request.evaluations = 8;
  request.threads = 1;
  request.out = dir.path() / "gains.json";
  const TuneResult result = tune(request);
  ASSERT_EQ(result.tuned.size(), 1u);
  EXPECT_EQ(result.labels[0], "ARC-LESO");
  ASSERT_TRUE(std::holds_alternative<control::ArcLesoGains>(result.tuned[0].gains));
  EXPECT_EQ(result.tuned[0].search.evaluations, 8);
  // The search keeps the best point it saw, the start among them (clamped into the box).
  EXPECT_LE(result.tuned[0].search.best_cost, result.tuned[0].start_cost);
  EXPECT_LT(result.tuned[0].search.best_cost, 1.0e-3);  // tracks: far below a failed run's 1 m
  const auto written = io::load_gains_file(result.gains_file, 1.0e-3);
  ASSERT_EQ(written.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<control::ArcLesoGains>(written[0]));
}

TEST(Tune, ScenarioAndControllerRefusalsComeBeforeAnyRun) {
  testing::TempDir dir;
  TuneRequest request;
  request.out = dir.path() / "gains.json";
  request.evaluations = 4;
  request.config = short_realistic_file(dir.path()).string();
  EXPECT_THROW((void)tune(request), io::InputError);  // --config without --controller
  request.controller = "arc-lesso";
  try {
    (void)tune(request);
    ADD_FAILURE() << "an unknown controller type was accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("arc-leso"), std::string::npos) << e.what();
  }
  request.controller = "arc-leso";
  request.campaign =
      testing::source_dir() / "scenarios" / "campaigns" / "realistic_uncertainty.toml";
  EXPECT_THROW((void)tune(request), io::InputError);  // --config with --campaign
  EXPECT_FALSE(std::filesystem::exists(request.out));
}

}  // namespace
}  // namespace hydrosteer::app
