// Runs that oscillate or ride the limits are not "completed" silently (issue 24 item 4): the
// realistic-tuned ABSMC-DO on a 300 rad/s spool (the review: 47 % of the samples
// saturated, 6.2 V of command-increment RMS) runs to its end in a saturated limit cycle, and
// summary.json says so; the same gains on the rig they were tuned on (150 rad/s) are healthy.
#include <fstream>
#include <limits>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hydrosteer/analysis/metrics.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/app/simulate.hpp"
#include "hydrosteer/control/absmc_do.hpp"
#include "hydrosteer/control/arc_leso.hpp"
#include "hydrosteer/io/scenario_toml.hpp"
#include "io_test_support.hpp"

namespace hydrosteer::app {
namespace {

/// The gains `reproduce` tuned for ABSMC-DO on the realistic rig (metrics.json's realistic
/// controllers, 360 evaluations, seed 1) that the held-out review kept.
control::AbsmcDoGains realistic_tuned_absmc_do() {
  control::AbsmcDoGains g;
  g.k1_per_s = 119.87484970794812;
  g.k2_per_s = 208.15969515439474;
  g.k3_per_s = 1489.4717554980798;
  g.switching_gain_m_per_s3 = 20.97775949094288;
  g.c1_per_s2 = 0.30949590962547685;
  g.c2_per_s = 0.9126156093903817;
  g.beta1_per_s = 19971.417649164017;
  g.beta2 = 211.92388998547702;
  g.observer_bandwidth_rad_per_s = 140.91396279409344;
  return g;
}

/// Runs `s` as `hydrosteer simulate` runs a file (no traces) and returns its summary.json.
nlohmann::json run_as_file(const std::filesystem::path& dir, const std::string& name,
                           const sim::Scenario& s) {
  const auto file = dir / (name + ".toml");
  {
    std::ofstream out(file);
    out << io::scenario_to_toml(s);
  }
  const auto out_dir = dir / ("out_" + name);
  auto request = testing::simulate_request(file.string(), out_dir);
  request.traces = io::TraceFormat::kNone;
  const testing::SimulateOutcome report = testing::simulate_as_cli(request);
  EXPECT_EQ(report.exit_code, 0) << report.text;
  std::ifstream in(out_dir / "summary.json");
  return nlohmann::json::parse(in);
}

nlohmann::json run_at_spool(const std::filesystem::path& dir, double spool_rad_per_s) {
  sim::Scenario s = analysis::realistic_scenario(analysis::PaperExperiment::kNoDisturbance);
  s.simulation.duration_s = 2.0;
  s.plant.valve.natural_frequency_rad_per_s = spool_rad_per_s;
  s.controller = realistic_tuned_absmc_do();
  return run_as_file(dir, "spool_" + std::to_string(static_cast<int>(spool_rad_per_s)), s);
}

TEST(RunHealth, TheTunedAbsmcDoOnA300RadPerSecondSpoolIsASaturatedLimitCycle) {
  testing::TempDir dir;
  const nlohmann::json fast = run_at_spool(dir.path(), 300.0);
  EXPECT_EQ(fast["run"]["status"], "completed");  // it ran to its end ...
  EXPECT_EQ(fast["run"]["health"], "saturated_limit_cycle")
      << fast["metrics_windows"].dump(1);  // ... badly
  const auto& after = fast["metrics_windows"]["after_transient"];
  EXPECT_GE(after["command_increment_rms_V"].get<double>(), analysis::kOscillationIncrement_V);
  EXPECT_GE(after["saturated_fraction"].get<double>(), analysis::kLimitCycleSaturatedFraction);

  const nlohmann::json nominal = run_at_spool(dir.path(), 150.0);
  EXPECT_EQ(nominal["run"]["status"], "completed");
  EXPECT_EQ(nominal["run"]["health"], "healthy") << nominal["metrics_windows"].dump(1);
}

// ARC-LESO's defaults on the paper's rig (4.2.1, its model set for the static valve and no
// latency, as reproduce runs it): healthy, with the oil column's compliance off as it is by
// default; with compliance_gain = 1 the same loop rides a saturated limit cycle (measured on the
// 6 s run: 1387 um RMSE after 0.5 s against 13.4 um), which is why it is off by default.
TEST(RunHealth, ArcLesoDefaultsAreHealthyOnThePapersRigAndTheCompliancePutsItInALimitCycle) {
  testing::TempDir dir;
  sim::Scenario s = analysis::paper_scenario(analysis::PaperExperiment::kNoDisturbance);
  s.simulation.duration_s = 2.0;
  control::ArcLesoGains arc;
  arc.spool_bandwidth_rad_per_s = 0.0;  // static valve (eq. 3)
  arc.latency_periods = 0;
  s.controller = arc;
  const nlohmann::json defaults = run_as_file(dir.path(), "arc_defaults", s);
  EXPECT_EQ(defaults["run"]["health"], "healthy") << defaults["metrics_windows"].dump(1);
  EXPECT_LT(defaults["metrics_windows"]["after_transient"]["rmse_m"].get<double>(), 1.0e-4);
  arc.compliance_gain = 1.0;
  s.controller = arc;
  const nlohmann::json compliance = run_as_file(dir.path(), "arc_compliance", s);
  EXPECT_EQ(compliance["run"]["status"], "completed");
  EXPECT_EQ(compliance["run"]["health"], "saturated_limit_cycle")
      << compliance["metrics_windows"].dump(1);
}

TEST(RunHealth, TheThresholdsSeparateTheThreeCases) {
  analysis::TrackingMetrics m;
  m.command_increment_rms_V = 0.5 * analysis::kOscillationIncrement_V;
  m.saturated_fraction = 0.5;  // at the limit often, but calm: a large move, not a cycle
  EXPECT_EQ(analysis::run_health(m), analysis::RunHealth::kHealthy);
  m.command_increment_rms_V = analysis::kOscillationIncrement_V;
  m.saturated_fraction = 0.0;
  EXPECT_EQ(analysis::run_health(m), analysis::RunHealth::kOscillating);
  m.saturated_fraction = analysis::kLimitCycleSaturatedFraction;
  EXPECT_EQ(analysis::run_health(m), analysis::RunHealth::kSaturatedLimitCycle);
  m.command_increment_rms_V = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(analysis::run_health(m), analysis::RunHealth::kHealthy);
}

}  // namespace
}  // namespace hydrosteer::app
