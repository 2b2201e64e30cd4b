// Each fault kind, injected into a real-time run of the nominal rig on the sim backend (the
// whole session: injector, supervisor, log rings, writer thread, log file): the supervisor
// reaches the safe state within the stated number of ticks after the onset, the loop keeps
// running to the end, and the log on disk holds every tick (none lost).
#include <gtest/gtest.h>

#include <optional>

#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/rt/session.hpp"
#include "hydrosteer/rt/sim_backend.hpp"
#include "rt_test_support.hpp"

namespace hydrosteer::rt {
namespace {

constexpr double kFaultRunDuration_s = 0.5;
constexpr double kOnset = 0.2;
constexpr std::int64_t kOnsetTick = 200;

struct FaultRun {
  SessionResult session;
  LogContents log;
};

FaultRun run_with(const FaultKind& kind, const SupervisorSettings& supervisor = {},
                  double duration_s = 0.0) {
  const sim::Scenario scenario = testing::nominal_scenario(kFaultRunDuration_s);
  testing::TempDir dir;
  SessionConfig config = testing::session_for(scenario, dir.path());
  config.supervisor = supervisor;
  config.supervisor.max_stall_s = 1.0;  // isolate the injected fault from host stalls
  config.faults.push_back({"injected", kind, kOnset, duration_s});
  std::optional<sim::Simulator> supply_loss;
  if (std::holds_alternative<SupplyLossFault>(kind)) {
    supply_loss.emplace(testing::make_simulator(
        scenario, std::get<SupplyLossFault>(kind).remaining_fraction));
  }
  SimBackend backend(testing::make_simulator(scenario), std::move(supply_loss));
  control::Proportional controller({}, 1.0e-3);
  LoopControl control;
  FaultRun run;
  run.session = run_session(backend, controller, testing::make_reference(scenario), config, control);
  run.log = read_log(config.log_file);
  return run;
}

/// The tick the supervisor latched (from the logged events), -1 if it did not.
std::int64_t latch_tick(const FaultRun& run, std::uint32_t& reason) {
  for (const auto& e : run.session.events) {
    if (e.kind == EventKind::kFaultLatched) {
      reason = e.code;
      return e.tick;
    }
  }
  return -1;
}

void expect_safe_within(const FaultRun& run, std::uint32_t reason_bit, std::int64_t ticks) {
  std::uint32_t first = 0;
  const std::int64_t latched = latch_tick(run, first);
  ASSERT_GE(latched, kOnsetTick) << "latched before the fault began (reason "
                                 << reason_name(first) << ")";
  EXPECT_NE(first & reason_bit, 0u) << "latched for " << reason_name(first);
  EXPECT_LE(latched - kOnsetTick, ticks);
  const LogRecord& last = run.log.records.back();
  EXPECT_NE(last.supervisor_reasons & reason_bit, 0u) << "reasons " << last.supervisor_reasons;
  EXPECT_EQ(last.supervisor_state, static_cast<std::uint8_t>(SupervisorState::kSafe));
  // From the latch on, the valve got the safe command on every tick.
  for (const auto& r : run.log.records) {
    if (r.tick > latched) {
      EXPECT_EQ(r.written_V, 0.0) << "tick " << r.tick;
    }
  }
  // Nothing lost: every tick 0..K is in the log file, in order, and the loop ran to the end.
  EXPECT_EQ(run.session.loop.records_lost, 0);
  ASSERT_EQ(run.log.records.size(), 501u);
  for (std::size_t i = 0; i < run.log.records.size(); ++i) {
    EXPECT_EQ(run.log.records[i].tick, static_cast<std::int64_t>(i));
  }
  EXPECT_EQ(run.session.loop.stop_reason, StopReason::kDurationReached);
  // The injection itself is in the fault history.
  bool injected = false;
  for (const auto& e : run.log.events) {
    injected |= e.kind == EventKind::kFaultInjected && e.tick == kOnsetTick;
  }
  EXPECT_TRUE(injected);
}

TEST(FaultInjection, PersistentSensorNanIsCaughtAfterMaxBadSamples) {
  // max_bad_samples = 3: three NaN samples are ridden through, the 4th (onset + 3) latches.
  expect_safe_within(run_with(SensorNanFault{SensorChannel::kPressure1}), kReasonSensorNonFinite, 3);
}

TEST(FaultInjection, SensorNanBurstShorterThanMaxBadSamplesIsRiddenThroughOnTheHeldCommand) {
  // 3 ms of NaN position: the controller holds its last command for the 3 ticks, the
  // supervisor counts and does not latch, and the loop runs on.
  const FaultRun run = run_with(SensorNanFault{SensorChannel::kPosition}, {}, 0.003);
  for (const auto& e : run.session.events) EXPECT_NE(e.kind, EventKind::kFaultLatched);
  ASSERT_EQ(run.log.records.size(), 501u);
  const double before = run.log.records[kOnsetTick - 1].command_V;
  ASSERT_NE(before, 0.0);
  for (std::int64_t k = kOnsetTick; k < kOnsetTick + 3; ++k) {
    const LogRecord& r = run.log.records[static_cast<std::size_t>(k)];
    EXPECT_EQ(r.written_V, before) << "tick " << k;
    EXPECT_EQ(r.controller_fault,
              static_cast<std::uint8_t>(control::Fault::kNonFiniteMeasurement));
  }
  EXPECT_EQ(run.log.records[kOnsetTick + 3].controller_fault, 0);
  EXPECT_EQ(run.session.loop.dropped_samples, 3);
  EXPECT_EQ(run.log.records.back().supervisor_state,
            static_cast<std::uint8_t>(SupervisorState::kRunning));
}

TEST(FaultInjection, SensorDropoutIsCaughtAfterMaxStaleTicks) {
  // max_stale_ticks = 3: the 4th tick without a fresh sample (onset + 3) latches.
  expect_safe_within(run_with(SensorDropoutFault{SensorChannel::kPosition}), kReasonLinkLoss, 3);
}

TEST(FaultInjection, StuckSensorIsCaughtAfterStuckTicks) {
  SupervisorSettings s;
  s.stuck_ticks = 20;  // the position sensor's noise changes every fresh sample
  expect_safe_within(run_with(StuckSensorFault{SensorChannel::kPosition}, s), kReasonSensorStuck, 20);
}

TEST(FaultInjection, SensorOffsetStepIsCaughtAsAnImpossibleRate) {
  // 5 mm in one tick is 5 m/s, above max_position_rate_m_per_s = 2.
  expect_safe_within(run_with(SensorOffsetFault{SensorChannel::kPosition, 0.005}),
                     kReasonSensorRate, 0);
}

TEST(FaultInjection, StuckValveIsCaughtByTheVelocityLimit) {
  // The valve stuck fully open (10 V) drives the piston towards its no-load velocity
  // (0.27 m/s), past the 0.25 m/s limit.
  expect_safe_within(run_with(StuckValveFault{10.0}), kReasonVelocity, 60);
}

TEST(FaultInjection, SupplyLossIsCaughtByThePressureSum) {
  expect_safe_within(run_with(SupplyLossFault{0.05}), kReasonSupplyPressure, 30);
}

TEST(FaultInjection, ABackendFaultTheBackendCannotApplyIsRefusedAtConfigure) {
  const sim::Scenario scenario = testing::nominal_scenario(kFaultRunDuration_s);
  testing::TempDir dir;
  SessionConfig config = testing::session_for(scenario, dir.path());
  config.faults.push_back({"loss", SupplyLossFault{}, 0.1, 0.0});
  SimBackend backend(testing::make_simulator(scenario));  // no supply-loss plant given
  control::Proportional controller({}, 1.0e-3);
  LoopControl control;
  EXPECT_THROW((void)run_session(backend, controller, testing::make_reference(scenario), config, control),
               std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(config.log_file));  // refused before anything exists
}

}  // namespace
}  // namespace hydrosteer::rt
