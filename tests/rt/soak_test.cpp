// The lossless soak in CI: 20 s at 1 kHz through the whole session (sim backend, supervisor,
// log rings, writer thread, log file). Every tick must reach the log file; none may be lost.
// The 10-minute version is a benchmark (bench/rt_latency_bench.cpp, bench/README.md).
#include <gtest/gtest.h>

#include "hydrosteer/control/absmc_do.hpp"
#include "hydrosteer/rt/session.hpp"
#include "hydrosteer/rt/sim_backend.hpp"
#include "rt_test_support.hpp"

namespace hydrosteer::rt {
namespace {

TEST(Soak, TwentySecondsAtOneKilohertzLoseNoRecord) {
  constexpr double kDuration = 20.0;
  const sim::Scenario scenario = testing::nominal_scenario(kDuration);
  testing::TempDir dir;
  SessionConfig config = testing::session_for(scenario, dir.path());
  config.ring_capacity = 4096;  // 4 s of writer stall before a loss: the default is 65 s
  SimBackend backend(testing::make_simulator(scenario));
  control::AbsmcDo controller(control::AbsmcDoGains{}, scenario.plant,
                              scenario.simulation.control_period_s);
  LoopControl control;
  const SessionResult r =
      run_session(backend, controller, testing::make_reference(scenario), config, control);
  EXPECT_EQ(r.loop.ticks_run, 20001);
  EXPECT_EQ(r.loop.records_lost, 0);
  EXPECT_EQ(r.loop.events_lost, 0);
  EXPECT_TRUE(r.log_ok) << r.log_error;
  EXPECT_EQ(r.stats.records_written, 20001u);
  const LogContents log = read_log(config.log_file);
  ASSERT_EQ(log.records.size(), 20001u);
  for (std::size_t i = 0; i < log.records.size(); ++i) {
    ASSERT_EQ(log.records[i].tick, static_cast<std::int64_t>(i));
  }
  std::cout << "[ soak ] 20 s: wake-up p50 " << r.stats.wakeup_latency.p50_us << " us, p99 "
            << r.stats.wakeup_latency.p99_us << " us, max " << r.stats.wakeup_latency.max_us
            << " us; TET p99.9 " << r.stats.tet.p999_us << " us; overruns " << r.loop.overruns
            << "\n";
}

}  // namespace
}  // namespace hydrosteer::rt
