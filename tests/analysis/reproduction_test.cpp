#include "hydrosteer/analysis/reproduction.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hydrosteer/analysis/cutting_load.hpp"
#include "hydrosteer/analysis/paper_results.hpp"

namespace hydrosteer::analysis {
namespace {

ReproductionInputs inputs() {
  ReproductionInputs in;
  in.cutting_load = synthesise_cutting_load();
  in.cutting_load_path = "synthesised";
  return in;
}

ReproductionSettings quick(int threads) {
  ReproductionSettings s;
  s.quick = true;
  s.tuning.evaluations = 4;
  s.threads = threads;
  return s;
}

std::string stem(const ScenarioRun& r) {
  return std::to_string(r.scenario) + "_" + std::to_string(r.controller);
}

// One quick reproduction end to end, and determinism: the same seed on one thread and on two
// gives bit-identical metrics JSON (the runs are scheduled differently, results are not).
TEST(Reproduction, QuickRunIsCompleteAndBitIdenticalAcrossThreadCounts) {
  const Reproduction serial = reproduce(quick(1), inputs());
  ASSERT_EQ(serial.experiments.size(), 4u);
  ASSERT_EQ(serial.controllers.size(), 6u);  // tuned PID/ABC/ABSMC-DO, then the paper's gains
  ASSERT_EQ(serial.tuning.size(), 3u);
  for (const auto& t : serial.tuning) EXPECT_EQ(t.search.evaluations, 4);
  ASSERT_EQ(serial.runs.size(), 24u);
  EXPECT_EQ(serial.effect_names.size(), 9u);  // ideal, seven effects, all
  EXPECT_EQ(serial.sensitivity.size(), 9u * 3u * 3u);
  for (const auto& r : serial.runs) {
    ASSERT_TRUE(r.outcome.trace.has_value());
    EXPECT_EQ(r.outcome.trace->rows(), 2001u);  // 2 s at 1 kHz
    const auto& label = serial.controllers[r.controller].label;
    const auto& source = serial.controllers[r.controller].gains_source;
    if (source == "tuned") {
      EXPECT_TRUE(r.outcome.result.ok()) << label << " on " << r.scenario;
      EXPECT_LT(r.outcome.metrics.whole_run.rmse_m, 5e-3) << label;
    }
  }
  EXPECT_FALSE(serial.paper_reference_feasibility.feasible);  // 0.1 m at 1 Hz: the valve can't
  for (const auto& f : serial.feasibility) EXPECT_TRUE(f.feasible);

  const Reproduction parallel = reproduce(quick(2), inputs());
  EXPECT_EQ(reproduction_json(serial, stem), reproduction_json(parallel, stem));
}

TEST(Reproduction, ChangingTheSeedChangesTheTuning) {
  // The seed draws the Latin hypercube points: a different seed explores different gains.
  auto scenario = paper_scenario(PaperExperiment::kNoDisturbance);
  scenario.simulation.duration_s = 1.0;
  const Experiment e = make_experiment(scenario);
  TuningSettings a;
  a.evaluations = 10;  // 3 of them Latin hypercube points
  TuningSettings b = a;
  b.seed = 2;
  const auto start = tuning_starts()[0].config;
  const auto ta = tune(e, start, a);
  const auto tb = tune(e, start, b);
  EXPECT_EQ(ta.search.cost_history.front(), tb.search.cost_history.front());  // the start
  EXPECT_NE(ta.search.cost_history, tb.search.cost_history);
  EXPECT_EQ(tune(e, start, a).search.cost_history, ta.search.cost_history);  // replayable
}

TEST(PaperResults, LogRatioDistance) {
  const std::vector<double> paper{1.0, 2.0};
  EXPECT_DOUBLE_EQ(log_ratio_distance(paper, paper), 0.0);
  // Off by e on one cell and 1/e on the other: RMS of (1, -1) = 1.
  const std::vector<double> sim{std::exp(1.0), 2.0 / std::exp(1.0)};
  EXPECT_NEAR(log_ratio_distance(sim, paper), 1.0, 1e-15);
  const std::vector<double> failed{std::nan(""), 2.0};
  EXPECT_NEAR(log_ratio_distance(failed, paper), std::log(1000.0) / std::sqrt(2.0), 1e-12);
  // Table 2 as printed: PID worst and ABSMC-DO best in every scenario (the ranking claim).
  for (std::size_t s = 0; s < 3; ++s) {
    EXPECT_GT(kPaperTable2[0][s].rmse_m, kPaperTable2[1][s].rmse_m);
    EXPECT_GT(kPaperTable2[1][s].rmse_m, kPaperTable2[2][s].rmse_m);
  }
  // Table 3: NRMSE = RMSE / 0.0295 (eq. 36 corrected) for every row.
  for (const auto& row : kPaperTable3) {
    EXPECT_NEAR(row.rmse_m / std::abs(row.max_signal_m), row.nrmse, 5e-5);
  }
}

}  // namespace
}  // namespace hydrosteer::analysis
