// The verdict of the comparison over U (issue 24's done-when criteria), computed rig by rig
// from runs whose figures are set by hand: each ratio and share below is worked out in the
// comments, so a change of the statistics' definitions fails here.
#include "hydrosteer/analysis/uncertainty_comparison.hpp"

#include <gtest/gtest.h>

namespace hydrosteer::analysis {
namespace {

constexpr double um = 1.0e-6;

UncertaintyComparison three_controllers_four_rigs_two_seeds() {
  UncertaintyComparison c;
  c.controllers = {{"A", control::PidGains{}, {}, {}, false},
                   {"B", control::PidGains{}, {}, {}, false},
                   {"ours", control::ArcLesoGains{}, {}, {}, true}};
  c.rigs.resize(4);
  c.seeds = {1, 2};
  c.runs.assign(3, {});
  for (std::size_t r = 0; r < 4; ++r) {
    for (std::size_t s = 0; s < 2; ++s) {
      const double d = static_cast<double>(r);
      UncertainRun a, b, o;
      a.rig = b.rig = o.rig = r;
      a.seed = b.seed = o.seed = c.seeds[s];
      a.metrics.rmse_m = (10.0 + d) * um;  // 10, 11, 12, 13: the best baseline at every rig
      b.metrics.rmse_m = (20.0 - d) * um;  // 20, 19, 18, 17
      o.metrics.rmse_m = (r == 3 ? 14.0 : 3.0) * um;
      a.metrics.command_increment_rms_V = 0.2;
      b.metrics.command_increment_rms_V = 0.4;
      o.metrics.command_increment_rms_V = r == 1 ? 0.35 : 0.1;  // above the 0.3 V median at rig 1
      c.runs[0].push_back(a);
      c.runs[1].push_back(b);
      c.runs[2].push_back(o);
    }
  }
  c.runs[1][0].status = sim::RunStatus::kDiverged;        // B fails once: counts as 1 m
  c.runs[2][2 * 2 + 1].health = RunHealth::kOscillating;  // ours oscillates once (rig 2)
  return c;
}

TEST(UncertaintyVerdict, RigByRigAgainstTheBestBaseline) {
  UncertaintyComparison c = three_controllers_four_rigs_two_seeds();
  summarise(c);
  const UncertaintyVerdict& v = c.verdict;
  EXPECT_EQ(v.ours, 2u);
  // A's worst (13 um) is below B's (its failed run: 1 m); A's median 11.5 below B's 18.5.
  EXPECT_EQ(v.best_worst_baseline, 0u);
  EXPECT_EQ(v.best_median_baseline, 0u);
  EXPECT_DOUBLE_EQ(c.summaries[0].median_rmse_m, 11.5 * um);
  EXPECT_DOUBLE_EQ(c.summaries[1].median_rmse_m, 18.5 * um);
  EXPECT_DOUBLE_EQ(c.summaries[1].max_rmse_m, kFailedRunCost_m);
  EXPECT_EQ(c.summaries[1].failed_runs, 1u);
  EXPECT_DOUBLE_EQ(c.summaries[2].median_rmse_m, 3.0 * um);  // six 3s and two 14s
  EXPECT_DOUBLE_EQ(v.worst_ratio, 14.0 / 13.0);
  EXPECT_DOUBLE_EQ(v.median_ratio, 3.0 / 11.5);
  // Rig 3: 14 against A's 13 -- the largest ratio, and the one rig where ours is not best.
  EXPECT_DOUBLE_EQ(v.max_rig_ratio, 14.0 / 13.0);
  EXPECT_EQ(v.max_rig, 3u);
  EXPECT_DOUBLE_EQ(v.best_fraction, 0.75);
  // Calm where our increment (0.1 V) is at most the baselines' median (0.3 V): not at rig 1.
  EXPECT_DOUBLE_EQ(v.calm_fraction, 0.75);
  EXPECT_EQ(c.summaries[2].unhealthy_runs, 1u);
  EXPECT_EQ(v.failed_or_oscillating, 1u);
  // The worst run of ours is on rig 3.
  EXPECT_EQ(c.runs[2][c.summaries[2].worst_run].rig, 3u);
}

TEST(UncertaintyVerdict, NeedsOursAndABaseline) {
  UncertaintyComparison c = three_controllers_four_rigs_two_seeds();
  for (auto& controller : c.controllers) controller.ours = false;
  EXPECT_THROW(summarise(c), std::invalid_argument);
}

}  // namespace
}  // namespace hydrosteer::analysis
