// `--set` overrides (io::ScenarioOverride), built-in paper scenarios, and the self-describing
// outputs of simulate: summary.json's metrics and warnings, trace.mat's settings struct.
#include <matio.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/analysis/reproduction.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/runtime_config.hpp"
#include "hydrosteer/app/simulate.hpp"
#include "hydrosteer/io/summary.hpp"
#include "hydrosteer/version.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::io {
namespace {

std::string error_of(const std::string& config, const std::vector<std::string>& sets) {
  std::vector<ScenarioOverride> overrides;
  for (const auto& s : sets) overrides.push_back(parse_override(s));
  try {
    (void)resolve_scenario(config, overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

TEST(Overrides, SetAKeyOfAFileOrABuiltinLaterWins) {
  const std::string file = (testing::source_dir() / "scenarios" / "nominal.toml").string();
  for (const std::string& config : {file, std::string("nominal")}) {
    const sim::Scenario s = resolve_scenario(
        config, {parse_override("plant.load.mass_kg=120"), parse_override("plant.load.mass_kg = 130"),
                 parse_override("reference.kind=sine"), parse_override("simulation.duration_s=0.5")});
    EXPECT_EQ(s.plant.load.mass_kg, 130.0) << config;
    EXPECT_EQ(s.simulation.duration_s, 0.5) << config;
  }
  // A built-in paper scenario keeps everything the override does not name.
  const sim::Scenario paper = resolve_scenario("paper_4_2_1_no_disturbance",
                                               {parse_override("plant.load.mass_kg=120")});
  sim::Scenario expected = analysis::paper_scenario(analysis::PaperExperiment::kNoDisturbance);
  EXPECT_EQ(paper.plant.load.mass_kg, 120.0);
  EXPECT_EQ(paper.controller.index(), expected.controller.index());
  EXPECT_EQ(paper.simulation.duration_s, expected.simulation.duration_s);
}

// Issue 22 item 16: `--set reference.kind=smooth_step` on a sine reference failed with
// "reference.amplitude_m: unknown key", a key the user never wrote (the file's sine had it).
TEST(Overrides, SwitchingAnAlternativeDropsTheKeysOnlyTheOldOneHad) {
  const std::string file = (testing::source_dir() / "scenarios" / "nominal.toml").string();
  for (const std::string& config : {file, std::string("nominal")}) {
    const sim::Scenario step = resolve_scenario(config, {parse_override("reference.kind=smooth_step")});
    ASSERT_TRUE(std::holds_alternative<sim::SmoothStepReference>(step.reference)) << config;
    EXPECT_EQ(std::get<sim::SmoothStepReference>(step.reference), sim::SmoothStepReference{});
    // Keys of the new alternative, before or after the switch, are taken.
    for (const auto& sets : {std::vector<std::string>{"reference.kind=smooth_step",
                                                      "reference.height_m=0.005"},
                             std::vector<std::string>{"reference.height_m=0.005",
                                                      "reference.kind=smooth_step"}}) {
      std::vector<ScenarioOverride> overrides;
      for (const auto& s : sets) overrides.push_back(parse_override(s));
      const sim::Scenario s = resolve_scenario(config, overrides);
      ASSERT_TRUE(std::holds_alternative<sim::SmoothStepReference>(s.reference)) << config;
      EXPECT_EQ(std::get<sim::SmoothStepReference>(s.reference).height_m, 0.005) << config;
    }
    // And back: the sine starts from its defaults where the step had no key.
    const sim::Scenario sine = resolve_scenario(
        config, {parse_override("reference.kind=ramp"), parse_override("reference.kind=sine")});
    ASSERT_TRUE(std::holds_alternative<sim::SineReference>(sine.reference)) << config;
    // A controller switched by --set (the [controller] table shares its keys with
    // design_plant): the paper PID's gains go, the design plant stays.
    const sim::Scenario pid = resolve_scenario(config, {parse_override("controller.type=pid")});
    EXPECT_TRUE(std::holds_alternative<control::PidGains>(pid.controller)) << config;
  }
  // A key of the old alternative that an override itself wrote is still named.
  const std::string error =
      error_of("nominal", {"reference.amplitude_m=0.01", "reference.kind=smooth_step"});
  EXPECT_NE(error.find("reference.amplitude_m"), std::string::npos) << error;
  EXPECT_NE(error.find("--set reference.amplitude_m=0.01"), std::string::npos) << error;
}

// Issue 22 item 21: a valid 8 mm stroke was refused by simulate because the runtime
// supervisor's default 5 mm envelope margin (a [supervisor] key nobody wrote) left no envelope.
TEST(Overrides, ASmallStrokeIsNotRefusedForASupervisorDefault) {
  const std::vector<ScenarioOverride> small{parse_override("plant.cylinder.stroke_m=0.008"),
                                            parse_override("reference.amplitude_m=0.001")};
  const sim::Scenario s = resolve_scenario("nominal", small);
  EXPECT_EQ(s.plant.cylinder.stroke_m, 0.008);
  const RuntimeConfig runtime = load_runtime_config("nominal", small);
  EXPECT_DOUBLE_EQ(runtime.supervisor.envelope_margin_m, 0.0004);  // a tenth of 4 mm
  // The paper's 160 mm stroke keeps the documented 5 mm.
  EXPECT_EQ(load_runtime_config("nominal", {parse_override("plant.load.mass_kg=100.0")})
                .supervisor.envelope_margin_m,
            0.005);
  // A margin the user states is theirs, and is still checked against the stroke.
  std::vector<ScenarioOverride> stated = small;
  stated.push_back(parse_override("supervisor.envelope_margin_m=0.005"));
  const std::string error = error_of("nominal", {"plant.cylinder.stroke_m=0.008",
                                                 "reference.amplitude_m=0.001",
                                                 "supervisor.envelope_margin_m=0.005"});
  EXPECT_NE(error.find("supervisor.envelope_margin_m: must be smaller than half the stroke"),
            std::string::npos)
      << error;
  EXPECT_THROW((void)load_runtime_config("nominal", stated), InputError);
}

TEST(Overrides, ErrorsAreTheFilesMessagesAtTheOverride) {
  EXPECT_EQ(error_of("nominal", {"plant.load.mass_kg=-1"}),
            "--set plant.load.mass_kg=-1: plant.load.mass_kg: -1 is out of range: must be a "
            "finite value in (0, inf) kg");
  EXPECT_TRUE(error_of("nominal", {"plant.load.mass_kg=heavy"})
                  .starts_with("--set plant.load.mass_kg=heavy: plant.load.mass_kg: "))
      << error_of("nominal", {"plant.load.mass_kg=heavy"});
  const std::string unknown = error_of("nominal", {"plant.load.mas_kg=1"});
  EXPECT_TRUE(unknown.starts_with("--set plant.load.mas_kg=1: plant.load.mas_kg: unknown key; "
                                  "did you mean 'mass_kg'? valid: mass_kg, "))
      << unknown;
  EXPECT_TRUE(error_of("nominal", {"plantt.load.mass_kg=1"}).starts_with("--set plantt"))
      << error_of("nominal", {"plantt.load.mass_kg=1"});
  // The same message as the file writes, without the position.
  const std::string in_file = [] {
    try {
      (void)parse_scenario("[plant.load]\nmass_kg = -1\n", "f.toml");
    } catch (const InputError& e) {
      return e.message();
    }
    return std::string();
  }();
  EXPECT_TRUE(error_of("nominal", {"plant.load.mass_kg=-1"}).ends_with(in_file)) << in_file;
  EXPECT_THROW((void)parse_override("no equals sign"), InputError);
  EXPECT_THROW((void)parse_override("=1"), InputError);
  EXPECT_FALSE(error_of("nominal", {"plant.load.mass_kg=1\nplant.load.mass_kg = 2"}).empty());
}

nlohmann::json summary(const std::filesystem::path& dir) {
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in);
}

TEST(SimulateOutputs, SummaryCarriesTheReproductionsMetricsVersionAndNoWarning) {
  testing::TempDir dir;
  app::SimulateRequest request = testing::simulate_request("", dir.path(), "absmc-do");
  request.traces = TraceFormat::kNone;
  const testing::SimulateOutcome report = testing::simulate_as_cli(request);
  ASSERT_EQ(report.exit_code, 0) << report.text;
  EXPECT_EQ(dir.entries(), 1u);
  const auto j = summary(dir.path());
  EXPECT_EQ(j["scenario"]["name"], std::string(app::kDefaultSimulateScenario));
  EXPECT_EQ(j["version"], std::string(hydrosteer::version()));
  EXPECT_EQ(j["git_commit"], std::string(hydrosteer::git_commit()));
  EXPECT_TRUE(j["warnings"].empty()) << j["warnings"];
  // The reproduction's run of 4.2.1 with the paper's ABSMC-DO gains (what metrics.json lists).
  const auto experiment = analysis::make_experiment(
      analysis::paper_scenario(analysis::PaperExperiment::kNoDisturbance));
  const auto paper = analysis::paper_gains();
  const auto outcome = analysis::run(experiment, paper.back().config);
  for (const char* window : {"whole_run", "after_transient"}) {
    const auto& m = std::string(window) == "whole_run" ? outcome.metrics.whole_run
                                                       : outcome.metrics.after_transient;
    const auto& s = j["metrics_windows"][window];
    EXPECT_EQ(s["nrmse"].get<double>(), m.nrmse) << window;
    EXPECT_EQ(s["iae_m_s"].get<double>(), m.iae_m_s) << window;
    EXPECT_EQ(s["rmse_m"].get<double>(), m.rmse_m) << window;
    EXPECT_EQ(s["saturated_fraction"].get<double>(), m.saturated_fraction) << window;
    EXPECT_EQ(s["command_increment_rms_V"].get<double>(), m.command_increment_rms_V) << window;
    EXPECT_EQ(s["samples"].get<std::int64_t>(), m.samples) << window;
  }
  EXPECT_LT(j["metrics_windows"]["after_transient"]["peak_abs_error_m"].get<double>(), 1e-3);
}

TEST(SimulateOutputs, ASaturatedRunWarnsInTheSummaryAndThroughWarn) {
  testing::TempDir dir;
  app::SimulateRequest request = testing::simulate_request("nominal", dir.path(), "");
  request.traces = TraceFormat::kNone;
  request.scenario.overrides = {parse_override("reference.amplitude_m=0.2")};
  std::string warned;
  request.warn = [&](const std::string& w) { warned += w; };
  const testing::SimulateOutcome report = testing::simulate_as_cli(request);
  ASSERT_EQ(report.exit_code, 0) << report.text;
  const auto j = summary(dir.path());
  ASSERT_GE(j["metrics_windows"]["whole_run"]["saturated_fraction"].get<double>(),
            kSaturationWarningFraction);
  bool saturation = false;
  bool infeasible = false;
  for (const auto& w : j["warnings"]) {
    saturation = saturation || w.get<std::string>().starts_with("the command was saturated");
    infeasible = infeasible || w.get<std::string>().starts_with("the reference is INFEASIBLE");
    EXPECT_NE(warned.find(w.get<std::string>().substr(0, 30)), std::string::npos) << w;
  }
  EXPECT_TRUE(saturation) << j["warnings"];
  EXPECT_TRUE(infeasible) << j["warnings"];
}

struct MatCloser {
  void operator()(mat_t* m) const noexcept { Mat_Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const noexcept { Mat_VarFree(v); }
};

matvar_t* field(matvar_t* parent, const char* name) {
  matvar_t* f = parent == nullptr ? nullptr : Mat_VarGetStructFieldByName(parent, name, 0);
  EXPECT_NE(f, nullptr) << name;
  return f;
}

std::string text_of(const matvar_t* v) {
  if (v == nullptr || v->class_type != MAT_C_CHAR) return {};
  return {static_cast<const char*>(v->data), v->nbytes};
}

TEST(SimulateOutputs, TraceMatHoldsTheSettingsStructAndTheCommit) {
  testing::TempDir dir;
  app::SimulateRequest request = testing::simulate_request("", dir.path(), "");
  request.scenario.overrides = {parse_override("plant.load.mass_kg=120")};
  const testing::SimulateOutcome report = testing::simulate_as_cli(request);  // the default: trace.mat + summary.json
  ASSERT_EQ(report.exit_code, 0) << report.text;
  EXPECT_EQ(dir.entries(), 2u);
  std::unique_ptr<mat_t, MatCloser> mat(Mat_Open((dir.path() / "trace.mat").c_str(),
                                                 MAT_ACC_RDONLY));
  ASSERT_TRUE(mat);
  std::unique_ptr<matvar_t, VarFreer> settings(Mat_VarRead(mat.get(), "settings"));
  ASSERT_TRUE(settings);
  ASSERT_EQ(settings->class_type, MAT_C_STRUCT);
  const matvar_t* mass = field(field(field(settings.get(), "plant"), "load"), "mass_kg");
  ASSERT_NE(mass, nullptr);
  ASSERT_EQ(mass->class_type, MAT_C_DOUBLE);
  EXPECT_EQ(*static_cast<const double*>(mass->data), 120.0);
  EXPECT_EQ(text_of(field(field(settings.get(), "controller"), "type")), "absmc-do");
  const matvar_t* ideal = field(field(settings.get(), "sensors"), "ideal");
  ASSERT_NE(ideal, nullptr);
  EXPECT_TRUE(ideal->isLogical);
  std::unique_ptr<matvar_t, VarFreer> provenance(Mat_VarRead(mat.get(), "hydrosteer"));
  ASSERT_TRUE(provenance);
  EXPECT_EQ(text_of(field(provenance.get(), "git_commit")), hydrosteer::git_commit());
  EXPECT_EQ(text_of(field(provenance.get(), "version")), hydrosteer::version());
  std::unique_ptr<matvar_t, VarFreer> trace(Mat_VarRead(mat.get(), "trace"));
  EXPECT_TRUE(trace);
}

}  // namespace
}  // namespace hydrosteer::io
