// analysis::run_lockstep / run_interleaved: K runs stepped in lockstep give each run exactly
// what running it alone gives, whatever the group, the controllers mixed in it, or runs that
// end earlier than the others; and the lockstep loop allocates nothing.

#include "hydrosteer/analysis/interleaved.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/closed_loop.hpp"
#include "support/allocation_counter.hpp"

namespace hydrosteer::analysis {
namespace {

bool same_bits(const TrackingMetrics& a, const TrackingMetrics& b) {
  static_assert(sizeof(TrackingMetrics) == sizeof(std::int64_t) + 12 * sizeof(double));
  return std::memcmp(&a, &b, sizeof a) == 0;
}

bool same_bits(const RunOutcome& a, const RunOutcome& b) {
  return a.result.status == b.result.status && a.result.ticks_recorded == b.result.ticks_recorded &&
         std::memcmp(&a.result.stop_time_s, &b.result.stop_time_s, sizeof(double)) == 0 &&
         std::memcmp(a.result.final_state.data(), b.result.final_state.data(),
                     sizeof(double) * model::PlantState::kSize) == 0 &&
         same_bits(a.metrics.whole_run, b.metrics.whole_run) &&
         same_bits(a.metrics.after_transient, b.metrics.after_transient) &&
         a.controller_name == b.controller_name;
}

/// Eight runs that differ in what a campaign varies (mass, noise seed), among them a shorter
/// one (it drops out of the lockstep first), another controller, the random force and
/// another reference.
std::vector<Experiment> mixed_runs() {
  sim::Scenario base = paper_scenario(PaperExperiment::kNoDisturbance);
  base.design_plant = base.plant;
  const Experiment base_experiment = make_experiment(base);
  std::vector<Experiment> runs;
  for (int i = 0; i < 7; ++i) {
    sim::Scenario s = base;
    s.plant.load.mass_kg *= 0.85 + 0.05 * i;
    s.sensors.seed = 100 + static_cast<std::uint64_t>(i);
    if (i == 2) s.simulation.duration_s = 2.0;   // ends first
    if (i == 3) s.controller = control::PidGains{};
    if (i == 5) {
      s.disturbance = paper_scenario(PaperExperiment::kExternalDisturbance).disturbance;
    }
    runs.emplace_back(base_experiment, s);
  }
  sim::Scenario sine = base;  // its own reference, built for it
  sine.reference = sim::SineReference{0.01, 0.5, 0.0, 0.0};
  sine.simulation.initial_position_m = 0.0;
  runs.emplace_back(base_experiment, sine);
  return runs;
}

TEST(Interleaved, EveryRunOfEveryGroupSizeIsBitIdenticalToRunningItAlone) {
  const std::vector<Experiment> runs = mixed_runs();
  std::vector<RunOutcome> alone;
  for (const auto& r : runs) alone.push_back(run(r));
  ASSERT_TRUE(alone[0].result.ok());
  ASSERT_EQ(alone[2].result.ticks_recorded, 2001);
  ASSERT_EQ(alone[3].controller_name, "pid");
  for (const std::size_t k : {std::size_t{1}, std::size_t{2}, std::size_t{4}, std::size_t{8}}) {
    const std::vector<RunOutcome> together = run_interleaved(runs, {}, k);
    ASSERT_EQ(together.size(), runs.size());
    for (std::size_t i = 0; i < runs.size(); ++i) {
      EXPECT_TRUE(same_bits(together[i], alone[i])) << "run " << i << ", groups of " << k;
    }
  }
  // The runs really differ (so equal-by-index is not equal-by-accident).
  EXPECT_FALSE(same_bits(alone[0], alone[1]));
}

TEST(Interleaved, TheLockstepLoopAllocatesNothing) {
  const std::vector<Experiment> runs = mixed_runs();
  std::vector<sim::Simulator> simulators;
  std::vector<control::AnyController> controllers;
  std::vector<MetricsObserver> observers(4);
  std::vector<sim::RunResult> results(4);
  for (std::size_t i = 0; i < 4; ++i) {
    simulators.push_back(runs[i].simulator());
    controllers.push_back(runs[i].controller());
  }
  const testing::AllocationScope scope;
  run_lockstep(std::span(simulators), std::span(controllers), std::span(observers),
               std::span(results));
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_TRUE(results[0].ok());
}

TEST(Interleaved, MismatchedSpansAndABadGroupSizeAreRefused) {
  const std::vector<Experiment> runs = mixed_runs();
  std::vector<sim::Simulator> simulators;
  simulators.push_back(runs[0].simulator());
  std::vector<control::AnyController> controllers;
  std::vector<MetricsObserver> observers(1);
  std::vector<sim::RunResult> results(1);
  EXPECT_THROW(run_lockstep(std::span(simulators), std::span(controllers), std::span(observers),
                            std::span(results)),
               std::invalid_argument);
  EXPECT_THROW((void)run_interleaved(runs, {}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace hydrosteer::analysis
