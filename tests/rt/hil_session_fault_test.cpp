// Packet-side faults through a whole real-time session on the HIL backend (plant server on
// 127.0.0.1 in a thread, lockstep so each run is deterministic): the supervisor reaches the
// safe state within the stated number of ticks after the fault, the valve gets the safe command
// from then on, the loop runs to its end and the log on disk holds every tick (none lost).
// tests/rt/hil_fault_test.cpp shows the same faults at the backend's read/write level.
#include <gtest/gtest.h>

#include "hil_support.hpp"
#include "rt_test_support.hpp"

namespace hydrosteer::rt {
namespace {

constexpr double kDuration_s = 0.3;
constexpr std::int64_t kTicks = 300;
constexpr std::uint32_t kSessionMaxStale = 3;

struct SessionRun {
  SessionResult session;
  LogContents log;
};

/// `measurement_faults` act on the plant server's outgoing measurements, `command_faults` on the
/// controller side's outgoing commands.
SessionRun run_hil_session(const LinkFaultSpec& measurement_faults,
                           const LinkFaultSpec& command_faults = {}) {
  const sim::Scenario scenario = testing::paper_nominal_scenario(kDuration_s);
  const PreSharedKey key = generate_key();
  testing::ServedPlant plant(scenario, key, measurement_faults);
  HilBackendOptions options = testing::options_for(scenario, plant.endpoint(), HilMode::kLockstep);
  options.max_stale_ticks = kSessionMaxStale;
  options.reply_window_periods = 30.0;  // 30 ms: a loaded host must not add stale ticks here
  options.faults = command_faults;
  HilBackend backend(key, options);
  control::AbsmcDo controller = testing::make_controller(scenario);
  testing::TempDir dir;
  SessionConfig config = testing::session_for(scenario, dir.path());
  config.supervisor.max_stale_ticks = static_cast<int>(kSessionMaxStale);
  LoopControl control;
  SessionRun run;
  run.session =
      run_session(backend, controller, testing::make_reference(scenario), config, control);
  run.log = read_log(config.log_file);
  plant.stop();
  return run;
}

void expect_safe_within(const SessionRun& run, std::int64_t onset, std::uint32_t reason_bit,
                        std::int64_t ticks) {
  std::int64_t latched = -1;
  std::uint32_t first = 0;
  for (const auto& e : run.session.events) {
    if (e.kind == EventKind::kFaultLatched) {
      latched = e.tick;
      first = e.code;
      break;
    }
  }
  ASSERT_GE(latched, onset) << "latched before the fault (reason " << reason_name(first) << ")";
  EXPECT_NE(first & reason_bit, 0u) << "latched for " << reason_name(first);
  EXPECT_LE(latched - onset, ticks);
  for (const auto& r : run.log.records) {
    if (r.tick > latched) {
      EXPECT_EQ(r.written_V, 0.0) << "tick " << r.tick;
    }
  }
  EXPECT_EQ(run.log.records.back().supervisor_state,
            static_cast<std::uint8_t>(SupervisorState::kSafe));
  EXPECT_EQ(run.session.loop.records_lost, 0);
  ASSERT_EQ(run.log.records.size(), static_cast<std::size_t>(kTicks + 1));
  for (std::size_t i = 0; i < run.log.records.size(); ++i) {
    EXPECT_EQ(run.log.records[i].tick, static_cast<std::int64_t>(i));
  }
  EXPECT_EQ(run.session.loop.stop_reason, StopReason::kDurationReached);
}

TEST(HilSessionFaults, BurstOfLostMeasurementsGoesSafeAfterMaxStaleTicks) {
  LinkFaultSpec faults;
  faults.loss_start_tick = 50;
  faults.loss_ticks = 20;
  expect_safe_within(run_hil_session(faults), 50, kReasonLinkLoss, kSessionMaxStale);
}

TEST(HilSessionFaults, BurstOfLostCommandsGoesSafe) {
  LinkFaultSpec faults;
  faults.loss_start_tick = 30;
  faults.loss_ticks = 10;
  // Command 30 lost: measurement 31 never comes; stale from 31, link lost at 31 + 3.
  expect_safe_within(run_hil_session({}, faults), 30, kReasonLinkLoss, kSessionMaxStale + 1);
}

TEST(HilSessionFaults, CorruptedMeasurementGoesSafeAtOnce) {
  LinkFaultSpec faults;
  faults.corrupt_tick = 40;
  expect_safe_within(run_hil_session(faults), 40, kReasonLinkIntegrity, 0);
}

TEST(HilSessionFaults, ReplayedMeasurementGoesSafeWithinOneTick) {
  LinkFaultSpec faults;
  faults.replay_tick = 25;  // measurement 24 sent again after 25: reported at 25 or 26
  expect_safe_within(run_hil_session(faults), 25, kReasonLinkIntegrity, 1);
}

TEST(HilSessionFaults, DelaySpikeGoesSafeAfterMaxStaleTicks) {
  LinkFaultSpec faults;
  faults.delay_tick = 50;
  faults.delay_s = 0.300;
  expect_safe_within(run_hil_session(faults), 50, kReasonLinkLoss, kSessionMaxStale);
}

TEST(HilSessionFaults, LinkIntegrityRuleCanBeSwitchedOff) {
  // With rejected_packets_to_latch = 0 a single corrupted packet is only held over (the
  // backend never applies it) and the run stays up: the rule, not the backend, decides.
  Supervisor supervisor(SupervisorSettings{.rejected_packets_to_latch = 0}, SupervisorPlant{},
                        1.0e-3, 0.0);
  ReadResult read;
  read.measurement.pressure1_Pa = 7.5e6;
  read.measurement.pressure2_Pa = 7.5e6;
  read.flags = kPacketRejected;
  (void)supervisor.check(SupervisorInput{0, &read, 0, 0, 1.0, 0});
  EXPECT_FALSE(supervisor.faulted());
  Supervisor strict(SupervisorSettings{}, SupervisorPlant{}, 1.0e-3, 0.0);
  (void)strict.check(SupervisorInput{0, &read, 0, 0, 1.0, 0});
  EXPECT_TRUE(strict.faulted());
  EXPECT_EQ(strict.first_reason(), kReasonLinkIntegrity);
}

}  // namespace
}  // namespace hydrosteer::rt
