// The ABC's adaptive estimates settle, judged as the report judges them
// (analysis::estimate_settling: the band around the final mean is 5 % of the estimate's range
// or 1 % of its projection box's width, whichever is larger), on a 20 s run of the paper's
// 4.2.1 scenario with the rig's sensor noise. 20 s, not the report's 6 s: a drift needs time to
// leave the band. The classical law (no sigma-modification, no dead zone: the ABC before this
// fix) runs alongside and must fail the same judgement, so the test cannot pass on the old code.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/metrics.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/analysis/reproduction.hpp"
#include "hydrosteer/control/abc.hpp"

namespace hydrosteer::analysis {
namespace {

constexpr double kRun_s = 20.0;
constexpr double kSettledBy_s = 4.0;

struct Settling {
  std::string signal;
  double settled_s;
  double range;
};

std::vector<Settling> settle(const control::AbcGains& gains) {
  auto scenario = paper_scenario(PaperExperiment::kNoDisturbance);
  scenario.simulation.duration_s = kRun_s;
  const Experiment experiment = make_experiment(scenario);
  RunOptions options;
  options.record_trace = true;
  const RunOutcome outcome = run(experiment, gains, options);
  EXPECT_TRUE(outcome.result.ok());
  const auto& trace = *outcome.trace;
  const auto time = trace.column("time_s");
  std::vector<Settling> out;
  for (const auto& [name, spec] : estimate_settling(experiment, gains)) {
    const auto x = trace.column("controller_" + name);
    const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
    out.push_back({name, settling_time(time, x, spec), *hi - *lo});
  }
  return out;
}

TEST(AbcAdaptation, EveryEstimateSettlesWhereTheClassicalLawDrifts) {
  const control::AbcGains robust;  // the paper's gains; default sigma = 10/s (delta = 0)
  const auto settled = settle(robust);
  ASSERT_EQ(settled.size(), 4u);
  for (const auto& s : settled) {
    SCOPED_TRACE(s.signal);
    EXPECT_LT(s.settled_s, kSettledBy_s);
    // The adaptation is on (theta3's gain is 0 by default: it stays nominal).
    if (s.signal != "theta3_estimate_per_s") {
      EXPECT_GT(s.range, 0.0);
    }
  }

  control::AbcGains classical = robust;
  classical.adaptation_leakage_per_s = 0.0;
  classical.adaptation_dead_zone_m_per_s2 = 0.0;
  const auto drifting = settle(classical);
  ASSERT_EQ(drifting.size(), 4u);
  // theta2^ and b^ drift: e3 shares the sensor noise with x2 and w (docs/controllers.md, ABC).
  for (const auto& s : drifting) {
    if (s.signal != "theta2_estimate_per_s2" && s.signal != "input_gain_ratio_estimate") continue;
    SCOPED_TRACE(s.signal);
    EXPECT_GT(s.settled_s, kRun_s / 2.0);
  }
}

}  // namespace
}  // namespace hydrosteer::analysis
