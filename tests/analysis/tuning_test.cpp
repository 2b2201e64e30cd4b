#include "hydrosteer/analysis/tuning.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "hydrosteer/analysis/paper_scenarios.hpp"

namespace hydrosteer::analysis {
namespace {

TEST(Minimise, SpendsExactlyTheBudgetAndFindsALogScaledMinimum) {
  const std::vector<SearchDimension> space{{"a", 1.0, 1.0e4, true}, {"b", -1.0, 1.0, false}};
  // Minimum at a = 100 (the middle of the log box), b = 0.3.
  const auto cost = [](std::span<const double> x) {
    const double la = std::log10(x[0]) - 2.0;
    return la * la + (x[1] - 0.3) * (x[1] - 0.3);
  };
  TuningSettings settings;
  settings.evaluations = 120;
  int calls = 0;
  int last_reported = 0;
  const auto result = minimise(space, std::vector<double>{10.0, -0.9}, cost, settings,
                               [&](int done, int total, double) {
                                 ++calls;
                                 last_reported = done;
                                 EXPECT_EQ(total, 120);
                               });
  EXPECT_EQ(result.evaluations, 120);
  EXPECT_EQ(result.cost_history.size(), 120u);
  EXPECT_EQ(calls, 120);
  EXPECT_EQ(last_reported, 120);
  EXPECT_NEAR(result.best_point[0], 100.0, 1.0);
  EXPECT_NEAR(result.best_point[1], 0.3, 0.01);
  EXPECT_LT(result.best_cost, 1e-4);
}

TEST(Minimise, SameSeedSameSearchOtherSeedOtherExploration) {
  const std::vector<SearchDimension> space{{"a", 1.0, 100.0, true}};
  const auto cost = [](std::span<const double> x) { return std::abs(std::sin(x[0])); };
  TuningSettings settings;
  settings.evaluations = 30;
  const auto a = minimise(space, std::vector<double>{5.0}, cost, settings);
  const auto b = minimise(space, std::vector<double>{5.0}, cost, settings);
  EXPECT_EQ(a.cost_history, b.cost_history);
  settings.seed = 99;
  const auto c = minimise(space, std::vector<double>{5.0}, cost, settings);
  EXPECT_NE(a.cost_history, c.cost_history);
}

TEST(Minimise, RejectsBadSpaces) {
  const auto cost = [](std::span<const double>) { return 0.0; };
  const std::vector<SearchDimension> inverted{{"a", 2.0, 1.0, false}};
  const std::vector<SearchDimension> log_zero{{"a", 0.0, 1.0, true}};
  EXPECT_THROW((void)minimise(inverted, std::vector<double>{1.5}, cost, {}), std::invalid_argument);
  EXPECT_THROW((void)minimise(log_zero, std::vector<double>{0.5}, cost, {}), std::invalid_argument);
  EXPECT_THROW((void)minimise({}, {}, cost, {}), std::invalid_argument);
}

TEST(TuningCost, RmseInflatedByChatteringAndSaturationFailedRunsCapped) {
  RunOutcome out;
  out.metrics.after_transient.samples = 10;
  out.metrics.after_transient.rmse_m = 1.0e-3;
  out.metrics.after_transient.command_total_variation_V_per_s = 100.0;  // smooth
  out.metrics.after_transient.saturated_fraction = 0.0;
  out.metrics.after_transient.command_increment_rms_V = 0.1;  // calm: a healthy run
  EXPECT_DOUBLE_EQ(tuning_cost(out), 1.0e-3);
  out.metrics.after_transient.command_total_variation_V_per_s = 600.0;  // 3x smooth: +2 w_c
  out.metrics.after_transient.saturated_fraction = 0.1;
  EXPECT_NEAR(tuning_cost(out), 1.0e-3 * (1.0 + 2.0 * kChatteringWeight + 0.1 * kSaturationWeight),
              1e-15);
  // A completed run in a saturated limit cycle is no solution, whatever its RMSE.
  out.metrics.after_transient.command_increment_rms_V = kOscillationIncrement_V;
  EXPECT_EQ(run_health(out.metrics.after_transient), RunHealth::kSaturatedLimitCycle);
  EXPECT_DOUBLE_EQ(tuning_cost(out), kFailedRunCost_m);
  out.metrics.after_transient.command_increment_rms_V = 0.1;
  out.result.status = sim::RunStatus::kDiverged;
  EXPECT_DOUBLE_EQ(tuning_cost(out), kFailedRunCost_m);
}

TEST(TuningCost, TheIncrementBoundPenalisesOnlyAboveTheLimit) {
  RunOutcome out;
  out.metrics.after_transient.samples = 10;
  out.metrics.after_transient.rmse_m = 1.0e-4;
  out.metrics.after_transient.command_total_variation_V_per_s = 5000.0;  // ignored by the bound
  out.metrics.after_transient.saturated_fraction = 0.0;
  const CostSettings bounded = bounded_increment_cost();
  EXPECT_DOUBLE_EQ(bounded.increment_limit_V, kValveIncrementLimit_V);
  out.metrics.after_transient.command_increment_rms_V = 0.9 * kValveIncrementLimit_V;
  EXPECT_DOUBLE_EQ(tuning_cost(out, bounded), 1.0e-4);
  out.metrics.after_transient.command_increment_rms_V = 1.1 * kValveIncrementLimit_V;
  EXPECT_NEAR(tuning_cost(out, bounded), 1.0e-4 * (1.0 + 0.1 * kIncrementWeight), 1e-15);
  // The paper tuning's default cost has no increment bound but the chattering penalty.
  EXPECT_GT(tuning_cost(out), tuning_cost(out, bounded));
}

TEST(TuningBudget, ScalesWithTheSearchedGainsAndHeldGainsAreNotSearched) {
  EXPECT_EQ(tuning_budget(3, kEvaluationsPerGain), 3 * kEvaluationsPerGain);
  EXPECT_EQ(tuning_budget(1, 1), 2);  // minimise's minimum
  const control::ControllerConfig pid = control::PidGains{};
  // By default PID holds its feedforward gains (the paper's PID has none) ...
  // ... and its measurement predictor's horizon (off, as the paper's PID).
  EXPECT_EQ(held_gains(pid, TuningSettings{}).size(), 3u);
  const auto all = search_space(pid);
  ASSERT_EQ(all.size(), 6u);
  const auto plain = search_space(pid, held_by_default(pid));
  ASSERT_EQ(plain.size(), 3u);
  for (const auto& d : plain) EXPECT_EQ(d.key.find("feedforward"), std::string::npos);
  // ... and a point sets only the searched gains.
  const auto feedforward = with_point(pid, std::vector<double>{100.0, 10.0, 0.1, 37.0, 0.2, 0.0});
  EXPECT_DOUBLE_EQ(std::get<control::PidGains>(feedforward).velocity_feedforward_V_s_per_m, 37.0);
  const auto held = with_point(pid, std::vector<double>{100.0, 10.0, 0.1}, held_by_default(pid));
  EXPECT_DOUBLE_EQ(std::get<control::PidGains>(held).velocity_feedforward_V_s_per_m, 0.0);
  EXPECT_DOUBLE_EQ(std::get<control::PidGains>(held).proportional_V_per_m, 100.0);
  const std::vector<std::string> unknown{"no_such_gain"};
  EXPECT_THROW((void)search_space(pid, unknown), std::invalid_argument);
  // The observer bandwidths are searched.
  for (const control::ControllerConfig& c : {control::ControllerConfig{control::AbcGains{}},
                                            control::ControllerConfig{control::AbsmcDoGains{}}}) {
    const auto space = search_space(c);
    EXPECT_TRUE(std::any_of(space.begin(), space.end(), [](const SearchDimension& d) {
      return d.key == "observer_bandwidth_rad_per_s";
    }));
  }
}

TEST(Tune, ProportionalGainImprovesOnItsStartWithinTheBudget) {
  auto scenario = paper_scenario(PaperExperiment::kNoDisturbance);
  scenario.simulation.duration_s = 1.0;
  scenario.sensors.ideal = true;
  const Experiment e = make_experiment(scenario);
  TuningSettings settings;
  settings.evaluations = 12;
  RunOptions options;
  options.transient_s = 0.2;
  const auto tuned = tune(e, control::ProportionalGains{50.0, 10.0}, settings, options);
  EXPECT_EQ(tuned.search.evaluations, 12);
  EXPECT_LT(tuned.search.best_cost, 0.5 * tuned.start_cost);
  const double kp = std::get<control::ProportionalGains>(tuned.gains).proportional_V_per_m;
  EXPECT_GT(kp, 50.0);  // a stiffer loop tracks better until the discrete loop's limit
  EXPECT_DOUBLE_EQ(std::get<control::ProportionalGains>(tuned.gains).output_limit_V, 10.0);
}

}  // namespace
}  // namespace hydrosteer::analysis
