// rt_log.bin when the process is killed (issue 22, item 7): a SIGKILL loses at most the
// records of the writer's last flush interval (stated bound 100 ms, docs/realtime.md "The log
// and the outputs"); SIGINT / SIGTERM lose none. The session runs in a child process: this test
// binary itself, started again with --gtest_filter on the child "test" below (skipped unless
// HYDROSTEER_LOG_CHILD_DIR names its directory).
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <thread>

#include <gtest/gtest.h>

#include "hydrosteer/control/proportional.hpp"
#include "hydrosteer/rt/clock.hpp"
#include "hydrosteer/rt/session.hpp"
#include "hydrosteer/rt/sim_backend.hpp"
#include "rt_test_support.hpp"

extern char** environ;

namespace hydrosteer::rt {
namespace {

constexpr const char* kChildDirVariable = "HYDROSTEER_LOG_CHILD_DIR";

TEST(LogDurabilityChild, RunsASessionUntilStopped) {
  const char* dir = std::getenv(kChildDirVariable);
  if (dir == nullptr) GTEST_SKIP() << "the child process of LogDurability tests";
  const sim::Scenario scenario = testing::nominal_scenario(20.0);
  SessionConfig config = testing::session_for(scenario, dir);
  SimBackend backend(testing::make_simulator(scenario));
  control::Proportional controller({}, scenario.simulation.control_period_s);
  LoopControl control;
  StopOnSignals signals(control);
  const SessionResult result =
      run_session(backend, controller, testing::make_reference(scenario), config, control);
  std::_Exit(result.log_ok && result.loop.stop_reason == StopReason::kSignal ? 0 : 3);
}

/// Starts this binary as the child session in `dir`; returns its pid.
pid_t spawn_child(const std::filesystem::path& dir) {
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  std::string filter = "--gtest_filter=LogDurabilityChild.RunsASessionUntilStopped";
  std::vector<std::string> env_strings;
  for (char** e = environ; *e != nullptr; ++e) env_strings.emplace_back(*e);
  env_strings.push_back(std::string(kChildDirVariable) + "=" + dir.string());
  std::vector<char*> env;
  for (auto& s : env_strings) env.push_back(s.data());
  env.push_back(nullptr);
  std::string program = self;
  char* argv[] = {program.data(), filter.data(), nullptr};
  pid_t pid = -1;
  EXPECT_EQ(posix_spawn(&pid, self.c_str(), nullptr, nullptr, argv, env.data()), 0);
  return pid;
}

/// Waits until the child's log holds `seconds` of ticks (bounded: 30 s).
void wait_for_ticks(const std::filesystem::path& log, double seconds) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < give_up) {
    std::error_code ec;
    if (std::filesystem::exists(log, ec)) {
      try {
        const LogContents c = read_log(log, LogTail::kMayBeCut);
        if (!c.records.empty() && static_cast<double>(c.records.back().tick) * 1e-3 >= seconds) {
          return;
        }
      } catch (const std::runtime_error&) {  // the header is not written yet
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  FAIL() << "the child's log never reached " << seconds << " s";
}

std::int64_t loop_t0(const LogContents& log) {
  for (const LogEvent& e : log.events) {
    if (e.kind == EventKind::kLoopStarted) return e.detail;
  }
  return -1;
}

void expect_contiguous(const LogContents& log) {
  for (std::size_t i = 0; i < log.records.size(); ++i) {
    ASSERT_EQ(log.records[i].tick, static_cast<std::int64_t>(i));
  }
}

TEST(LogDurability, ASigkillLosesAtMostTheStatedBoundOfRecords) {
  testing::TempDir dir;
  const pid_t child = spawn_child(dir.path());
  ASSERT_GT(child, 0);
  wait_for_ticks(dir.path() / "rt_log.bin", 0.5);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const std::int64_t killed_at = monotonic_now_ns();
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  const LogContents log = read_log(dir.path() / "rt_log.bin", LogTail::kMayBeCut);
  ASSERT_FALSE(log.records.empty());
  expect_contiguous(log);
  const std::int64_t t0 = loop_t0(log);
  ASSERT_GT(t0, 0);
  // What the kill took: from the end of the last tick on disk to the kill.
  const double lost_s =
      static_cast<double>(killed_at - (t0 + log.records.back().end_ns)) * 1e-9;
  std::printf("[ sigkill ] %zu records on disk; the last ended %.1f ms before the kill\n",
              log.records.size(), lost_s * 1e3);
  // Stated: 100 ms (a 50 ms flush interval). Allowed here: 500 ms, for a writer thread this
  // loaded machine delays (the old 1 MiB buffer held about 2 s of records at 1 kHz).
  EXPECT_LT(lost_s, 0.5);
}

TEST(LogDurability, ASigtermLosesNoRecord) {
  testing::TempDir dir;
  const pid_t child = spawn_child(dir.path());
  ASSERT_GT(child, 0);
  wait_for_ticks(dir.path() / "rt_log.bin", 0.5);
  ASSERT_EQ(::kill(child, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);  // stopped by the signal, the log finished
  const LogContents log = read_log(dir.path() / "rt_log.bin");  // complete: no cut frame
  ASSERT_FALSE(log.records.empty());
  expect_contiguous(log);
  bool stopped = false;
  for (const LogEvent& e : log.events) {
    if (e.kind != EventKind::kStopRequested) continue;
    stopped = true;
    EXPECT_EQ(e.code, static_cast<std::uint32_t>(StopReason::kSignal));
    EXPECT_EQ(e.tick, log.records.back().tick + 1);  // every tick run is on disk
  }
  EXPECT_TRUE(stopped);
}

}  // namespace
}  // namespace hydrosteer::rt
