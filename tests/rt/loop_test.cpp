#include "hydrosteer/rt/loop.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include "hydrosteer/control/absmc_do.hpp"
#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/rt/faults.hpp"
#include "hydrosteer/rt/log_convert.hpp"
#include "hydrosteer/rt/sim_backend.hpp"
#include "rt_test_support.hpp"
#include "support/allocation_counter.hpp"

namespace hydrosteer::rt {
namespace {

using namespace std::chrono_literals;
constexpr double kLoopPeriod_s = 1.0e-3;

/// Drains a ring into a vector (test side).
std::vector<LogRecord> drain(SpscRing<LogRecord>& ring) {
  std::vector<LogRecord> out;
  LogRecord r;
  while (ring.try_pop(r)) out.push_back(r);
  return out;
}

TEST(RealTimeLoop, TheSimBackendRecordsExactlyWhatTheSimulatorRecords) {
  const sim::Scenario scenario = testing::nominal_scenario(0.3);
  const sim::Reference reference = testing::make_reference(scenario);
  // Offline: Simulator::run with a trace.
  sim::Simulator offline = testing::make_simulator(scenario);
  control::AbsmcDo offline_controller(control::AbsmcDoGains{}, scenario.plant, kLoopPeriod_s);
  sim::TraceRecorder expected = sim::TraceRecorder::for_run<control::AbsmcDo>(offline);
  ASSERT_TRUE(offline.run(offline_controller, expected).ok());
  // Real time: the same plant behind the sim backend, the same controller type.
  SimBackend backend(testing::make_simulator(scenario));
  bring_up(backend);
  control::AbsmcDo controller(control::AbsmcDoGains{}, scenario.plant, kLoopPeriod_s);
  SupervisorSettings relaxed;
  relaxed.max_stall_s = 100.0;  // a scheduling stall must not override the controller here
  Supervisor supervisor(relaxed, testing::plant_of(scenario), kLoopPeriod_s, 0.0);
  SpscRing<LogRecord> records(1024);
  SpscRing<LogEvent> events(64);
  LoopControl control;
  const LoopResult result = run_loop(backend, controller, reference, supervisor,
                                     LogSink{records, events}, control, {kLoopPeriod_s, 300, {}});
  EXPECT_EQ(result.ticks_run, 301);
  EXPECT_EQ(result.records_lost, 0);
  const auto logged = drain(records);
  const sim::TraceRecorder actual =
      to_trace(logged, std::span<const std::string_view>(control::AbsmcDo::kSignalNames));
  ASSERT_EQ(actual.rows(), expected.rows());
  ASSERT_EQ(actual.column_names(), expected.column_names());
  for (std::size_t c = 0; c < expected.column_count(); ++c) {
    const auto a = actual.column(c);
    const auto e = expected.column(c);
    EXPECT_EQ(std::memcmp(a.data(), e.data(), a.size() * sizeof(double)), 0)
        << expected.column_names()[c] << " differs";
  }
}

TEST(RealTimeLoop, ATickAllocatesNothingAndKeepsTheAbsoluteSchedule) {
  const sim::Scenario scenario = testing::nominal_scenario(0.2);
  const sim::Reference reference = testing::make_reference(scenario);
  SimBackend backend(testing::make_simulator(scenario));
  FaultInjector<SimBackend> hardware(backend, {}, kLoopPeriod_s);
  bring_up(hardware);
  control::Proportional controller({}, 1.0e-3);
  Supervisor supervisor({}, testing::plant_of(scenario), kLoopPeriod_s, 0.0);
  SpscRing<LogRecord> records(1024);
  SpscRing<LogEvent> events(64);
  LoopControl control;
  LoopResult result;
  std::size_t allocations = 0;
  {
    hydrosteer::testing::AllocationScope scope;
    result = run_loop(hardware, controller, reference, supervisor, LogSink{records, events},
                      control, {kLoopPeriod_s, 200, OverrunPolicy::kContinue});
    allocations = scope.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  const auto logged = drain(records);
  ASSERT_EQ(logged.size(), 201u);
  const auto period_ns = static_cast<std::int64_t>(kLoopPeriod_s * 1e9);
  for (std::size_t i = 0; i < logged.size(); ++i) {
    EXPECT_EQ(logged[i].tick, static_cast<std::int64_t>(i));
    EXPECT_EQ(logged[i].due_ns, logged[i].tick * period_ns);  // t0 + k T, never accumulated
    EXPECT_GE(logged[i].wake_ns, logged[i].due_ns);           // never early
    EXPECT_GE(logged[i].end_ns, logged[i].wake_ns);
  }
}

/// A backend whose read at `stall_tick` takes `stall` (a host stall, a slow driver).
struct StallingBackend {
  std::int64_t stall_tick = 10;
  std::chrono::milliseconds stall{30};
  double last_written = std::numeric_limits<double>::quiet_NaN();
  std::int64_t writes = 0;
  bool stalled = false;
  ReadResult read(std::int64_t tick) noexcept {
    // Once, at the first tick at or after stall_tick (host noise may have skipped it).
    if (!stalled && stall_tick >= 0 && tick >= stall_tick) {
      stalled = true;
      std::this_thread::sleep_for(stall);
    }
    ReadResult r;
    r.measurement.time_s = static_cast<double>(tick) * kLoopPeriod_s;
    r.measurement.position_m = 1.0e-6 * static_cast<double>(tick);
    r.measurement.pressure1_Pa = r.measurement.pressure2_Pa = 7.5e6;
    return r;
  }
  WriteResult write(std::int64_t, double voltage_V) noexcept {
    last_written = voltage_V;
    ++writes;
    return {};
  }
  double safe_voltage() const noexcept { return 0.0; }
  void configure() {}
  void activate() {}
  void deactivate() noexcept {}
};
static_assert(HardwareInterface<StallingBackend>);

struct StallRun {
  LoopResult result;
  std::vector<LogRecord> records;
  Supervisor supervisor{{}, {}, kLoopPeriod_s, 0.0};
  StallingBackend backend;
};

StallRun run_with_stall(OverrunPolicy policy, double max_stall_s) {
  StallRun run;
  SupervisorSettings settings;
  settings.max_stall_s = max_stall_s;
  run.supervisor = Supervisor(settings, {}, kLoopPeriod_s, 0.0);
  control::ProportionalGains gains;
  control::Proportional controller(gains, kLoopPeriod_s);
  const sim::Reference reference = sim::SineReference{};
  SpscRing<LogRecord> records(1024);
  SpscRing<LogEvent> events(64);
  LoopControl control;
  run.result = run_loop(run.backend, controller, reference, run.supervisor,
                        LogSink{records, events}, control, {kLoopPeriod_s, 100, policy});
  run.records = drain(records);
  return run;
}

TEST(RealTimeLoop, ContinuePolicyRunsTheLateTicksAndTheSupervisorActsOnTheStall) {
  const StallRun run = run_with_stall(OverrunPolicy::kContinue, 0.02);
  EXPECT_EQ(run.result.ticks_run, 101);  // every tick, the late ones back to back
  EXPECT_GE(run.result.overruns, 1);
  EXPECT_EQ(run.result.skipped_ticks, 0);
  EXPECT_EQ(run.result.records_lost, 0);
  // Tick 11 woke about 29 ms late (> 20 ms): an overrun fault, valve safe, loop still running.
  EXPECT_NE(run.supervisor.reasons() & kReasonOverrun, 0u);
  EXPECT_LE(run.supervisor.fault_tick(), run.backend.stall_tick + 1 + 5);  // noise: a few ticks
  EXPECT_EQ(run.records.back().written_V, 0.0);
  EXPECT_EQ(run.records.back().tick, 100);
}

TEST(RealTimeLoop, SkipPolicyJumpsToTheNextSlotWithoutDrift) {
  const StallRun run = run_with_stall(OverrunPolicy::kSkip, 1.0);
  EXPECT_GE(run.result.overruns, 1);
  EXPECT_GE(run.result.skipped_ticks, 28);  // ~30 slots passed during the 30 ms stall
  EXPECT_EQ(run.result.ticks_run + run.result.skipped_ticks, 101);
  std::size_t stalled = 0;
  while (stalled < run.records.size() && run.records[stalled].tick < 10) ++stalled;
  ASSERT_LT(stalled + 1, run.records.size());
  EXPECT_GE(run.records[stalled + 1].tick, run.records[stalled].tick + 28);
  const auto period_ns = static_cast<std::int64_t>(kLoopPeriod_s * 1e9);
  for (const auto& r : run.records) EXPECT_EQ(r.due_ns, r.tick * period_ns);
}

TEST(RealTimeLoop, StopSafelyPolicyEndsTheRunWithTheValveSafe) {
  const StallRun run = run_with_stall(OverrunPolicy::kStopSafely, 1.0);
  EXPECT_EQ(run.result.stop_reason, StopReason::kOverrunPolicy);
  EXPECT_LE(run.result.last_tick, 10);
  EXPECT_NE(run.supervisor.reasons() & kReasonOverrun, 0u);
  EXPECT_EQ(run.backend.last_written, 0.0);  // the stop write
}

TEST(RealTimeLoop, StopSafelyReportsTheLatchedStateInRtStats) {
  // Issue 22 item 8: rt_stats.json said state running, reasons_seen none, while its history
  // showed the overrun latch (the last record was pushed before the policy latched).
  const StallRun run = run_with_stall(OverrunPolicy::kStopSafely, 1.0);
  ASSERT_FALSE(run.records.empty());
  EXPECT_EQ(run.records.back().supervisor_state, static_cast<std::uint8_t>(SupervisorState::kSafe));
  RunStatistics stats;  // as the writer keeps it: from the last record
  stats.supervisor_state = run.records.back().supervisor_state;
  stats.supervisor_reasons = run.records.back().supervisor_reasons;
  const nlohmann::json j =
      nlohmann::json::parse(rt_stats_json(RunDescription{}, run.result, stats, {}, {}));
  EXPECT_EQ(j["faults"]["supervisor"]["state"], "safe") << j["faults"].dump();
  EXPECT_EQ(j["faults"]["supervisor"]["reasons_seen"], "overrun") << j["faults"].dump();
}

TEST(RealTimeLoop, AStopRequestEndsTheLoopAndMakesTheValveSafe) {
  StallingBackend backend;
  backend.stall_tick = -1;
  control::Proportional controller({}, 1.0e-3);
  Supervisor supervisor({}, {}, kLoopPeriod_s, 0.0);
  const sim::Reference reference = sim::SineReference{};
  SpscRing<LogRecord> records(1 << 14);
  SpscRing<LogEvent> events(64);
  LoopControl control;
  std::thread stopper([&] {
    std::this_thread::sleep_for(50ms);
    control.request_stop(StopReason::kSignal);
  });
  const LoopResult result = run_loop(backend, controller, reference, supervisor,
                                     LogSink{records, events}, control, {kLoopPeriod_s, -1, {}});
  stopper.join();
  EXPECT_EQ(result.stop_reason, StopReason::kSignal);
  EXPECT_GT(result.ticks_run, 10);
  EXPECT_EQ(backend.last_written, 0.0);
  EXPECT_EQ(backend.writes, result.ticks_run + 1);
}

}  // namespace
}  // namespace hydrosteer::rt
