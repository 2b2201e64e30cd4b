// The simulate pipeline: exit codes, and no output at all for invalid input.
#include "hydrosteer/app/simulate.hpp"

#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/app/preflight.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::app {
namespace {

TEST(Simulate, InvalidConfigWritesNothingAndExitsWith2) {
  testing::TempDir dir;
  for (const char* file : {"misspelt_key.toml", "stroke_exceeds_volume.toml", "bad_csv_value.toml",
                           "does_not_exist.toml"}) {
    const auto out = dir.path() / file;
    const testing::SimulateOutcome report = testing::simulate_all(testing::simulate_request(testing::io_data(file).string(), out, ""));
    EXPECT_EQ(report.exit_code, 2) << file;
    EXPECT_NE(report.text.find(file), std::string::npos) << report.text;
    EXPECT_FALSE(std::filesystem::exists(out)) << file;
  }
  EXPECT_EQ(dir.entries(), 0u);
}

// Issue 22 item 19: a controller's constructor refusing its design plant was reported as
// "nominal: absmc-do: ..." (the scenario's name), not at the file and key the user wrote.
TEST(Simulate, AControllerRefusingItsDesignPlantIsPlacedAtTheKeyTheUserWrote) {
  sim::Scenario s = analysis::paper_scenario(analysis::PaperExperiment::kNoDisturbance);
  s.name = "nominal";
  s.controller = control::AbsmcDoGains{};
  s.design_plant = s.plant;
  // No input gain g_n (a case the loader refuses first; the rule is the constructor's).
  s.design_plant->fluid.return_pressure_Pa = s.design_plant->fluid.supply_pressure_Pa;
  const auto refusal = [&](const io::KeyPositions* where) {
    try {
      (void)preflight(s, {}, where);
    } catch (const io::InputError& e) {
      return std::string(e.what());
    }
    return std::string("<accepted>");
  };
  EXPECT_EQ(refusal(nullptr),
            "nominal: controller.design_plant: absmc-do: the nominal plant has no positive "
            "input gain g_n");
  io::KeyPositions where("study.toml");
  where.remember("controller", {"study.toml", 3, 1});
  where.remember("controller.design_plant", {"study.toml", 7, 1});
  EXPECT_EQ(refusal(&where),
            "study.toml:7:1: controller.design_plant: absmc-do: the nominal plant has no "
            "positive input gain g_n");
  // Designed on [plant] (no [controller.design_plant]): [controller], saying so.
  s.design_plant.reset();
  s.plant.fluid.return_pressure_Pa = s.plant.fluid.supply_pressure_Pa;
  const std::string on_plant = refusal(&where);
  EXPECT_EQ(on_plant.rfind("study.toml:3:1: controller: absmc-do: ", 0), 0U) << on_plant;
  EXPECT_NE(on_plant.find("the controller is designed on [plant]"), std::string::npos)
      << on_plant;
}

TEST(Simulate, UnknownControllerOverrideWritesNothing) {
  testing::TempDir dir;
  const testing::SimulateOutcome report = testing::simulate_all(testing::simulate_request("", dir.path() / "out", "no-such-law"));
  EXPECT_EQ(report.exit_code, 2);
  EXPECT_EQ(dir.entries(), 0u);
}

TEST(Simulate, CsvReferenceScenarioRunsAndWritesTheThreeFiles) {
  testing::TempDir dir;
  const testing::SimulateOutcome report =
      testing::simulate_all(testing::simulate_request(testing::io_data("csv_reference_ok.toml").string(), dir.path(), ""));
  ASSERT_EQ(report.exit_code, 0) << report.text;
  for (const char* f : {"trace.csv", "trace.mat", "summary.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir.path() / f)) << f;
  }
  EXPECT_EQ(dir.entries(), 3u);
  std::ifstream in(dir.path() / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["settings"]["reference"]["kind"], "csv");
  EXPECT_EQ(j["run"]["rows"], 201);  // 0.2 s at 1 kHz, both ends
}

TEST(Simulate, BuiltinOpenLoopRunsWithoutAController) {
  testing::TempDir dir;
  const testing::SimulateOutcome report = testing::simulate_all(testing::simulate_request("open_loop", dir.path(), ""));
  ASSERT_EQ(report.exit_code, 0) << report.text;
  std::ifstream in(dir.path() / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["run"]["controller"], "open_loop");
  EXPECT_EQ(j["settings"]["open_loop"]["kind"], "sine");
  // A 1 V peak command: the profile, not a controller, drives the valve. The metric is the
  // voltage at the valve, so it is 1 V to within one step of the 12-bit D/A on +-10 V.
  EXPECT_NEAR(j["metrics"]["peak_abs_command_V"].get<double>(), 1.0, 20.0 / 4096.0);
}

// --trace none records no trace (nothing written needs it) and writes the summary a traced run
// writes, byte for byte but for the measured run-time estimate: the same rows (from the
// metrics' sample count), metrics, final state and findings. Closed and open loop.
TEST(Simulate, TraceNoneRecordsNoTraceAndWritesTheTracedRunsSummary) {
  testing::TempDir dir;
  const auto summary_without_estimate = [](const std::filesystem::path& file) {
    std::ifstream in(file);
    auto j = nlohmann::json::parse(in);
    j["budget"].erase("estimated_run_time_s");
    return j;
  };
  for (const char* scenario : {"", "open_loop"}) {
    SimulateRequest none;
    none.scenario.config = scenario;
    none.out_dir = dir.path() / (std::string(scenario) + "none");
    none.traces = io::TraceFormat::kNone;
    SimulateRequest csv = none;
    csv.out_dir = dir.path() / (std::string(scenario) + "csv");
    csv.traces = io::TraceFormat::kCsv;
    const SimulateResult untraced = simulate(none);
    const SimulateResult traced = simulate(csv);
    ASSERT_EQ(untraced.code, ExitCode::kOk) << scenario;
    EXPECT_FALSE(untraced.run.outcome.trace.has_value()) << scenario;
    ASSERT_TRUE(traced.run.outcome.trace.has_value()) << scenario;
    EXPECT_EQ(untraced.files, std::vector<std::filesystem::path>{none.out_dir / "summary.json"});
    const auto a = summary_without_estimate(none.out_dir / "summary.json");
    const auto b = summary_without_estimate(csv.out_dir / "summary.json");
    EXPECT_EQ(a["run"]["rows"], traced.run.outcome.trace->rows()) << scenario;
    EXPECT_GT(a["run"]["rows"].get<std::int64_t>(), 1000) << scenario;
    EXPECT_EQ(a, b) << scenario;
    // The printed lines differ only in the files written.
    const auto without_files = [](std::string text) {
      return text.substr(0, text.find("wrote"));
    };
    EXPECT_EQ(without_files(simulate_text(untraced)), without_files(simulate_text(traced)));
  }
}

}  // namespace
}  // namespace hydrosteer::app
