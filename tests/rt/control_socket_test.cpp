// The control socket of a running session: stats, set-gains (validated off the loop, applied
// at a tick boundary, bumpless for PID, refused with the reason), clear-fault, stop.
#include <sys/stat.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include <nlohmann/json.hpp>

#include "hydrosteer/control/pid.hpp"
#include "hydrosteer/rt/control_server.hpp"
#include "hydrosteer/rt/session.hpp"
#include "hydrosteer/rt/sim_backend.hpp"
#include "rt_test_support.hpp"

namespace hydrosteer::rt {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

json ask(const std::filesystem::path& socket, const json& request) {
  return json::parse(control_request(socket, request.dump()));
}

/// Retries until the server listens (it starts with the session).
json ask_when_up(const std::filesystem::path& socket, const json& request) {
  for (int attempt = 0; attempt < 200; ++attempt) {
    try {
      return ask(socket, request);
    } catch (const std::runtime_error&) {
      std::this_thread::sleep_for(10ms);
    }
  }
  throw std::runtime_error("control socket never came up");
}

/// Validates like `hydrosteer run`: PID gains only, within their table's bounds.
control::ControllerConfig validate_pid(const std::string& text, const std::string& source) {
  const json j = json::parse(text);
  control::PidGains g;
  g.proportional_V_per_m = j.at("proportional_V_per_m").get<double>();
  if (!(g.proportional_V_per_m >= 0.0)) {
    throw std::invalid_argument(source + ": proportional_V_per_m must lie in [0, inf] V/m");
  }
  return g;
}

TEST(ControlSocket, StatsGainsClearFaultAndStop) {
  const sim::Scenario scenario = testing::nominal_scenario(30.0);  // stopped by ctl long before
  testing::TempDir dir;
  SessionConfig config = testing::session_for(scenario, dir.path());
  config.control_socket = dir.path() / "ctl.sock";
  config.validate_gains = validate_pid;
  // After the clear the PID catches up with the reference at full valve opening (legitimately
  // faster than 0.25 m/s); this test is about the socket, so the velocity check is off.
  config.supervisor.max_velocity_m_per_s = 0.0;
  config.faults.push_back({"nan", SensorNanFault{SensorChannel::kPosition}, 0.3, 0.05});
  SimBackend backend(testing::make_simulator(scenario));
  control::Pid controller(control::PidGains{}, scenario.simulation.control_period_s);
  LoopControl control;
  SessionResult result;
  std::thread loop([&] {
    result = run_session(backend, controller, testing::make_reference(scenario), config, control);
  });

  const json stats = ask_when_up(config.control_socket, {{"command", "stats"}});
  while (control.ticks.load() < 100) std::this_thread::sleep_for(5ms);
  EXPECT_TRUE(stats["ok"].get<bool>());
  EXPECT_TRUE(stats.contains("wakeup_latency_us"));
  // Bad gains: refused with the reason, the loop keeps its gains.
  const json bad = ask(config.control_socket,
                       {{"command", "set-gains"}, {"source", "bad.json"},
                        {"text", R"({"proportional_V_per_m": -5})"}});
  EXPECT_FALSE(bad["ok"].get<bool>());
  EXPECT_NE(bad["message"].get<std::string>().find("proportional_V_per_m"), std::string::npos);
  // Good gains: applied at a tick boundary.
  const json good = ask(config.control_socket,
                        {{"command", "set-gains"}, {"source", "good.json"},
                         {"text", R"({"proportional_V_per_m": 3000})"}});
  EXPECT_TRUE(good["ok"].get<bool>()) << good.dump();
  // Wait for the NaN fault (0.3 s) to latch, then clear it once the fault is gone (0.35 s).
  while (control.ticks.load() < 450) std::this_thread::sleep_for(10ms);
  const json faulted = ask(config.control_socket, {{"command", "stats"}});
  EXPECT_EQ(faulted["supervisor"]["state"], "safe") << faulted.dump();
  EXPECT_TRUE(ask(config.control_socket, {{"command", "clear-fault"}})["ok"].get<bool>());
  std::this_thread::sleep_for(50ms);
  const json cleared_stats = ask(config.control_socket, {{"command", "stats"}});
  EXPECT_EQ(cleared_stats["supervisor"]["state"], "running") << cleared_stats.dump();
  EXPECT_FALSE(ask(config.control_socket, {{"command", "fly"}})["ok"].get<bool>());
  EXPECT_TRUE(ask(config.control_socket, {{"command", "stop"}})["ok"].get<bool>());
  loop.join();

  EXPECT_EQ(result.loop.stop_reason, StopReason::kControlCommand);
  EXPECT_EQ(result.loop.records_lost, 0);
  EXPECT_EQ(controller.gains().proportional_V_per_m, 3000.0);
  ASSERT_EQ(result.gains.size(), 2u);
  EXPECT_NE(result.gains[0].outcome.find("rejected"), std::string::npos);
  EXPECT_EQ(result.gains[1].outcome, "applied");
  const std::int64_t applied_tick = result.gains[1].tick;
  EXPECT_GT(applied_tick, 0);
  // Bumpless: the command does not jump at the change (PID re-initialises its integrator).
  const LogContents log = read_log(config.log_file);
  const auto& before = log.records[static_cast<std::size_t>(applied_tick - 1)];
  const auto& at = log.records[static_cast<std::size_t>(applied_tick)];
  ASSERT_EQ(at.tick, applied_tick);
  EXPECT_LT(std::abs(at.command_V - before.command_V), 0.5);
  bool latched = false, cleared = false;
  for (const auto& e : result.events) {
    latched |= e.kind == EventKind::kFaultLatched && e.code == kReasonSensorNonFinite;
    cleared |= e.kind == EventKind::kFaultCleared;
  }
  EXPECT_TRUE(latched);
  EXPECT_TRUE(cleared);
  EXPECT_FALSE(std::filesystem::exists(config.control_socket));  // removed at the end
}

TEST(ControlSocket, ARefusedSetGainsIsListedInGainChangesWithItsReasonAndSequence) {
  const sim::Scenario scenario = testing::nominal_scenario(30.0);  // stopped by ctl
  testing::TempDir dir;
  SessionConfig config = testing::session_for(scenario, dir.path());
  config.control_socket = dir.path() / "ctl.sock";
  // As `hydrosteer run` validates a gains file: the loader throws io::InputError, a
  // std::runtime_error, not a std::invalid_argument.
  config.validate_gains = [](const std::string&, const std::string& source) -> control::ControllerConfig {
    throw std::runtime_error(source + ":1: gains.kp: unknown key (did you mean 'kp_V_per_m'?)");
  };
  SimBackend backend(testing::make_simulator(scenario));
  control::Pid controller(control::PidGains{}, scenario.simulation.control_period_s);
  LoopControl control;
  SessionResult result;
  std::thread loop([&] {
    result = run_session(backend, controller, testing::make_reference(scenario), config, control);
  });
  (void)ask_when_up(config.control_socket, {{"command", "stats"}});
  const json refused = ask(config.control_socket,
                           {{"command", "set-gains"}, {"source", "typo.json"}, {"text", "{}"}});
  EXPECT_FALSE(refused["ok"].get<bool>());
  ASSERT_TRUE(refused.contains("sequence")) << refused.dump();
  EXPECT_EQ(refused["sequence"].get<std::uint32_t>(), 1u);
  EXPECT_TRUE(ask(config.control_socket, {{"command", "stop"}})["ok"].get<bool>());
  loop.join();
  ASSERT_EQ(result.gains.size(), 1u);
  EXPECT_EQ(result.gains[0].sequence, 1u);
  EXPECT_NE(result.gains[0].outcome.find("rejected: typo.json:1: gains.kp: unknown key"),
            std::string::npos)
      << result.gains[0].outcome;
}

TEST(ControlSocket, TheSocketFileIsMode0600) {
  testing::TempDir dir;
  const auto path = dir.path() / "ctl.sock";
  const mode_t old_mask = ::umask(0022);  // a usual umask, not the strict one the server uses
  ControlServer server(path, [](const std::string&) { return std::string("{}"); });
  ::umask(old_mask);
  struct stat info {};
  ASSERT_EQ(::stat(path.c_str(), &info), 0);
  EXPECT_TRUE(S_ISSOCK(info.st_mode));
  EXPECT_EQ(info.st_mode & 07777, 0600u) << std::oct << (info.st_mode & 07777);
}

TEST(ControlSocket, ASecondServerOnALiveSocketIsRefused) {
  testing::TempDir dir;
  const auto path = dir.path() / "ctl.sock";
  ControlServer first(path, [](const std::string&) { return std::string("{}"); });
  first.start();
  EXPECT_THROW(ControlServer(path, [](const std::string&) { return std::string("{}"); }),
               std::runtime_error);
  first.stop();
  EXPECT_THROW((void)control_request(path, "{}", 0.5), std::runtime_error);  // nobody there
}

}  // namespace
}  // namespace hydrosteer::rt
