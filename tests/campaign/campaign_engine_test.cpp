// The campaign's runner and threaded engine: thread invariance, a stop between batches and its
// resume, replay, and the robust statistic. (The CLI-level tests, MPI ranks and kill -9, are
// the scripts next to this file.)
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "hydrosteer/analysis/tuning.hpp"
#include "hydrosteer/campaign/config.hpp"
#include "hydrosteer/campaign/engine.hpp"
#include "hydrosteer/campaign/runner.hpp"
#include "hydrosteer/campaign/store.hpp"

namespace hydrosteer::campaign {
namespace {

namespace fs = std::filesystem;

fs::path source_dir() {
  const char* dir = std::getenv("HYDROSTEER_SOURCE_DIR");
  return dir != nullptr ? fs::path(dir) : fs::path(HYDROSTEER_SOURCE_DIR_FALLBACK);
}

Campaign invariance_campaign() {
  return load_campaign(source_dir() / "tests/campaign/data/invariance.toml");
}

/// A fresh directory for one test's databases.
fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("hydrosteer_campaign_engine_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same_record(const CampaignRunRecord& a, const CampaignRunRecord& b) {
  EXPECT_EQ(a.run_index, b.run_index);
  EXPECT_EQ(a.sample_index, b.sample_index);
  EXPECT_EQ(a.controller_index, b.controller_index);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.status, b.status);
  ASSERT_EQ(a.parameters.size(), b.parameters.size());
  for (std::size_t i = 0; i < a.parameters.size(); ++i) {
    EXPECT_TRUE(same_bits(a.parameters[i], b.parameters[i])) << "parameter " << i;
  }
  ASSERT_EQ(a.metrics.size(), b.metrics.size());
  for (std::size_t i = 0; i < a.metrics.size(); ++i) {
    const bool both_missing = std::isnan(a.metrics[i]) && std::isnan(b.metrics[i]);
    EXPECT_TRUE(both_missing || same_bits(a.metrics[i], b.metrics[i]))
        << "run " << a.run_index << " metric " << i << ": " << a.metrics[i] << " vs "
        << b.metrics[i];
  }
}

CampaignEngineResult run_into(const CampaignRunner& runner, const fs::path& db, int threads,
                              const std::atomic<bool>* stop = nullptr, std::size_t batch = 5) {
  CampaignStore store = CampaignStore::create(db, runner.campaign().resolved_toml, runner.layout());
  return run_campaign(runner, store,
                      CampaignEngineOptions{.threads = threads, .batch_runs = batch, .stop = stop});
}

TEST(CampaignRunner, IndexingIsSampleMajorWithEveryControllerPerSample) {
  const Campaign campaign = invariance_campaign();
  const CampaignRunner runner(campaign);
  ASSERT_EQ(campaign.controllers.size(), 2U);
  ASSERT_EQ(runner.run_count(), 24U);
  EXPECT_EQ(runner.sample_of(5), 2U);
  EXPECT_EQ(runner.controller_of(5), 1U);
  // Both controllers of one sample see the same plant and noise (common random numbers).
  const CampaignRunRecord a = runner.run(4);
  const CampaignRunRecord b = runner.run(5);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.parameters, b.parameters);
  EXPECT_EQ(a.status, "completed");
  const auto names = runner.layout().metric_names;
  const auto rmse = std::find(names.begin(), names.end(), "after_transient_rmse_m");
  ASSERT_NE(rmse, names.end());
  const double rmse_m = a.metrics[static_cast<std::size_t>(rmse - names.begin())];
  EXPECT_GT(rmse_m, 0.0);   // a run happened: not the NaN of an unrun record
  EXPECT_LT(rmse_m, 1e-3);  // ABSMC-DO tracks within a millimetre
}

TEST(CampaignEngine, OneAndTwoThreadsStoreTheSameRecords) {
  const Campaign campaign = invariance_campaign();
  const CampaignRunner runner(campaign);
  const fs::path dir = scratch("threads");
  const CampaignEngineResult one = run_into(runner, dir / "one.sqlite", 1);
  const CampaignEngineResult two = run_into(runner, dir / "two.sqlite", 2);
  EXPECT_EQ(one.stored_now, runner.run_count());
  EXPECT_EQ(two.stored_now, runner.run_count());
  const CampaignStore a = CampaignStore::open_read_only(dir / "one.sqlite");
  const CampaignStore b = CampaignStore::open_read_only(dir / "two.sqlite");
  for (std::size_t i = 0; i < runner.run_count(); ++i) {
    expect_same_record(a.load_run(i), b.load_run(i));
  }
  fs::remove_all(dir);
}

TEST(CampaignEngine, StopsBetweenBatchesAndResumeCompletesWithoutDuplicates) {
  const Campaign campaign = invariance_campaign();
  const CampaignRunner runner(campaign);
  const fs::path dir = scratch("stop");
  std::atomic<bool> stop{false};
  std::size_t batches = 0;
  {
    CampaignStore store = CampaignStore::create(dir / "c.sqlite", campaign.resolved_toml,
                                                runner.layout());
    const CampaignEngineResult first = run_campaign(
        runner, store,
        CampaignEngineOptions{.threads = 2, .batch_runs = 5, .stop = &stop,
                              .progress = [&](std::size_t, std::size_t, std::size_t, double) {
                                if (++batches == 2) stop = true;  // like SIGINT mid-campaign
                              }});
    EXPECT_TRUE(first.interrupted);
    EXPECT_EQ(first.stored_now, 10U);  // the two batches before the flag, nothing more
    EXPECT_EQ(store.stored_runs(), 10U);
  }
  stop = false;
  CampaignStore resumed = CampaignStore::resume(dir / "c.sqlite", campaign.resolved_toml);
  EXPECT_EQ(resumed.pending_runs().size(), runner.run_count() - 10);
  const CampaignEngineResult rest =
      run_campaign(runner, resumed, CampaignEngineOptions{.threads = 2, .batch_runs = 5});
  EXPECT_FALSE(rest.interrupted);
  EXPECT_EQ(rest.stored_now, runner.run_count() - 10);
  EXPECT_EQ(resumed.stored_runs(), runner.run_count());
  EXPECT_TRUE(resumed.pending_runs().empty());
  for (std::size_t i = 0; i < runner.run_count(); ++i) {
    expect_same_record(resumed.load_run(i), runner.run(i));
  }
  fs::remove_all(dir);
}

TEST(CampaignRunner, ReplayGivesTheStoredMetricsWithATrace) {
  const Campaign campaign = invariance_campaign();
  const CampaignRunner runner(campaign);
  for (std::size_t i : {0U, 7U, 23U}) {
    const analysis::RunOutcome outcome = runner.replay(i);
    ASSERT_TRUE(outcome.trace.has_value());
    expect_same_record(make_run_record(runner, i, outcome), runner.run(i));
  }
}

TEST(CampaignRunner, ARunFromTheBaseAssemblyEqualsOneBuiltFromScratch) {
  // The runner builds each run's assembly from the base one (reusing the reference and the
  // random force when the sample leaves them alone); a fresh build of the run's scenario must
  // give the same record, bit for bit.
  const Campaign campaign = invariance_campaign();
  const CampaignRunner runner(campaign);
  for (std::size_t i : {0U, 9U, 21U}) {
    const analysis::Experiment fresh = analysis::make_experiment(runner.scenario(i), campaign.inputs);
    analysis::RunOptions options;
    options.transient_s = campaign.transient_s;
    CampaignRunRecord scratch = make_run_record(runner, i, analysis::run(fresh, options));
    expect_same_record(scratch, runner.run(i));
  }
}

TEST(CampaignRunner, TheResolvedConfigGivesTheSameRuns) {
  // Replay and resume read the database's resolved config, not the file.
  const Campaign campaign = invariance_campaign();
  const Campaign again = parse_campaign(campaign.resolved_toml, "resolved");
  const CampaignRunner a(campaign);
  const CampaignRunner b(again);
  ASSERT_EQ(a.run_count(), b.run_count());
  for (std::size_t i : {1U, 12U, 22U}) expect_same_record(a.run(i), b.run(i));
}

TEST(RobustTuning, TheBestCostIsTheStatisticOverTheFixedSamples) {
  const Campaign campaign = load_campaign(source_dir() / "tests/campaign/data/tune.toml");
  const CampaignRunner runner(campaign);
  std::vector<analysis::Experiment> samples;
  for (std::size_t s = 0; s < campaign.plan.sample_count(); ++s) {
    samples.push_back(runner.sample_experiment(s));
  }
  ASSERT_EQ(samples.size(), 4U);
  analysis::RobustTuningSettings settings;
  settings.search.evaluations = 8;
  settings.statistic = analysis::RobustStatistic::kP95;
  settings.threads = 2;
  analysis::RunOptions options;
  options.transient_s = campaign.transient_s;
  const analysis::TunedController tuned =
      analysis::tune_robust(samples, campaign.controllers[0].config, settings, options);
  EXPECT_EQ(tuned.search.evaluations, 8);
  EXPECT_LT(tuned.search.best_cost, tuned.start_cost);
  // Common random numbers: the tuned gains' cost, recomputed on the same samples, is exactly
  // the best cost the search saw (the samples did not change between evaluations).
  std::vector<double> costs;
  for (const auto& sample : samples) {
    costs.push_back(analysis::tuning_cost(analysis::run(sample, tuned.gains, options)));
  }
  EXPECT_EQ(analysis::robust_statistic(costs, analysis::RobustStatistic::kP95),
            tuned.search.best_cost);
  // ... and it is the statistic over the samples, not one sample's cost.
  EXPECT_GT(*std::max_element(costs.begin(), costs.end()),
            *std::min_element(costs.begin(), costs.end()));
}

TEST(RobustStatistic, MeanP95AndMaxAsNumpy) {
  std::vector<double> costs{5.0, 1.0, 3.0, 2.0, 4.0};
  EXPECT_DOUBLE_EQ(analysis::robust_statistic(costs, analysis::RobustStatistic::kMean), 3.0);
  EXPECT_DOUBLE_EQ(analysis::robust_statistic(costs, analysis::RobustStatistic::kMax), 5.0);
  // numpy.percentile([1, 2, 3, 4, 5], 95) = 4.8 (position 0.95 * 4 = 3.8).
  EXPECT_DOUBLE_EQ(analysis::robust_statistic(costs, analysis::RobustStatistic::kP95), 4.8);
  std::vector<double> none;
  EXPECT_THROW((void)analysis::robust_statistic(none, analysis::RobustStatistic::kMean),
               std::invalid_argument);
}

}  // namespace
}  // namespace hydrosteer::campaign
