#pragma once
/// \file
/// One real-time run with every piece wired: fault injection around the backend, the
/// supervisor, the log rings and writer thread, the optional control socket, the loop on its
/// own thread with the requested OS options. Backend-agnostic (a template over the
/// HardwareInterface), so the sim, hil and comedi backends share it, and it drives the backend's
/// lifecycle (hardware.hpp): configure, activate, the loop, deactivate. Configure and activate
/// errors (bad faults for this backend, an absent device or plant server) throw before anything
/// is created (the log file's directory included); output errors (no log file, socket in use)
/// throw before the loop starts.

#include <bit>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <cmath>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "hydrosteer/control/controller.hpp"
#include "hydrosteer/rt/control_server.hpp"
#include "hydrosteer/rt/faults.hpp"
#include "hydrosteer/rt/log_convert.hpp"
#include "hydrosteer/rt/log_writer.hpp"
#include "hydrosteer/rt/loop.hpp"
#include "hydrosteer/rt/realtime_setup.hpp"
#include "hydrosteer/rt/session_observer.hpp"
#include "hydrosteer/rt/supervisor.hpp"

namespace hydrosteer::rt {

struct SessionConfig {
  LoopSettings loop;
  RealtimeOptions realtime;
  SupervisorSettings supervisor;
  SupervisorPlant plant;
  std::vector<FaultSpec> faults;
  std::size_t ring_capacity = 1 << 16;  ///< records (65 s at 1 kHz of writer stall)
  std::filesystem::path log_file;
  std::string header_json;              ///< version, resolved config, signal names
  std::filesystem::path control_socket; ///< empty: no control socket
  /// Validates a set-gains file's text off the loop: returns the gains for the running
  /// controller or throws std::invalid_argument with the reason.
  std::function<control::ControllerConfig(const std::string& text, const std::string& source)>
      validate_gains;
  /// Called (from the loop thread, before the first tick) with each refused OS option.
  std::function<void(const std::string&)> on_warning;
  /// Called once the loop runs and the socket listens (e.g. to print "running").
  std::function<void()> on_started;
  /// A non-real-time observer (the browser panel, rt/panel.hpp), or none.
  std::shared_ptr<SessionObserver> observer;
};

struct SessionResult {
  LoopResult loop;
  RunStatistics stats;
  std::vector<LogEvent> events;
  std::vector<GainChange> gains;
  RealtimeReport realtime;
  bool log_ok = true;
  std::string log_error;
};

namespace detail {
/// Serves ctl requests for one session.
class ControlHandler {
 public:
  ControlHandler(LoopControl& control, const LogWriter& writer, const SessionConfig& config)
      : control_(control), writer_(writer), config_(config) {}

  std::string operator()(const std::string& line) {
    using nlohmann::json;
    json request;
    try {
      request = json::parse(line);
    } catch (const json::parse_error&) {
      return json{{"ok", false}, {"message", "request is not JSON"}}.dump();
    }
    const std::string command = request.value("command", "");
    if (command == "stats") return stats().dump();
    if (command == "stop") {
      control_.request_stop(StopReason::kControlCommand);
      return json{{"ok", true}, {"message", "stopping: the valve goes safe, the log is finished"}}
          .dump();
    }
    if (command == "clear-fault") {
      const auto state = control_.supervisor_state.load(std::memory_order_relaxed);
      control_.clear_fault_requests.fetch_add(1, std::memory_order_relaxed);
      return json{{"ok", true},
                  {"message", state == 0 ? "no fault latched (nothing to clear)"
                                         : "fault cleared at the next tick"}}
          .dump();
    }
    if (command == "set-gains") return set_gains(request).dump();
    if (command == "trigger-fault") return trigger_fault(request).dump();
    return json{{"ok", false},
                {"message", "unknown command '" + command +
                                "'; valid: stats, set-gains, clear-fault, stop, trigger-fault"}}
        .dump();
  }

  std::vector<GainChange> gain_changes() const {
    std::lock_guard lock(mutex_);
    return changes_;
  }

 private:
  nlohmann::json stats() const {
    const RunStatistics s = writer_.statistics();
    const auto pct = [](const Percentiles& p) {
      return nlohmann::json{{"p50", p.p50_us}, {"p99", p.p99_us}, {"p999", p.p999_us},
                            {"max", p.max_us}};
    };
    return {{"ok", true},
            {"ticks", control_.ticks.load(std::memory_order_relaxed)},
            {"overruns", control_.overruns.load(std::memory_order_relaxed)},
            {"log_records_lost", control_.records_lost.load(std::memory_order_relaxed)},
            {"dropped_samples", control_.dropped_samples.load(std::memory_order_relaxed)},
            {"records_written", s.records_written},
            {"supervisor",
             {{"state", std::string(state_name(static_cast<SupervisorState>(
                            control_.supervisor_state.load(std::memory_order_relaxed))))},
              {"reason", std::string(reason_name(
                             control_.supervisor_reason.load(std::memory_order_relaxed)))},
              {"fault_tick", control_.fault_tick.load(std::memory_order_relaxed)}}},
            {"wakeup_latency_us", pct(s.wakeup_latency)},
            {"period_jitter_us", pct(s.period_jitter)},
            {"tet_us", pct(s.tet)}};
  }

  /// {"command": "trigger-fault", "fault": NAME}: starts the [faults] entry NAME now, for its
  /// duration_s (FaultInjector::watch_triggers).
  nlohmann::json trigger_fault(const nlohmann::json& request) {
    const auto* name = request.contains("fault") ? request["fault"].get_ptr<const std::string*>()
                                                 : nullptr;
    std::string valid;
    for (const auto& f : config_.faults) valid += (valid.empty() ? "" : ", ") + f.name;
    if (config_.faults.empty()) {
      return {{"ok", false},
              {"message", "this run was started without faults: nothing to inject (start it "
                          "with --fault KIND:...,start_s=S; a start beyond the run's end makes "
                          "it on-demand only)"}};
    }
    for (std::size_t i = 0; i < config_.faults.size(); ++i) {
      if (name == nullptr || config_.faults[i].name != *name) continue;
      std::lock_guard lock(mutex_);
      ++trigger_serial_;
      control_.fault_trigger.store((trigger_serial_ << 8) | i, std::memory_order_relaxed);
      return {{"ok", true},
              {"message", "fault '" + *name + "' (" +
                              std::string(fault_kind_name(config_.faults[i].kind)) +
                              ") injected at the next tick"}};
    }
    return {{"ok", false},
            {"message", "no fault named '" + (name ? *name : std::string()) + "'; valid: " + valid}};
  }

  nlohmann::json set_gains(const nlohmann::json& request) {
    const std::string source = request.value("source", "gains");
    const std::string text = request.value("text", "");
    GainChange change;
    std::lock_guard lock(mutex_);
    change.sequence = ++sequence_;
    try {
      if (!config_.validate_gains) throw std::invalid_argument("this loop takes no new gains");
      const control::ControllerConfig gains = config_.validate_gains(text, source);
      change.type = std::string(control::type_name(gains));
      change.outcome = "applied";
      control_.gains.publish(GainsRequest{gains, change.sequence});
      changes_.push_back(change);
      return {{"ok", true},
              {"sequence", change.sequence},
              {"message", "gains for '" + change.type +
                              "' validated; applied at the next tick boundary"}};
    } catch (const std::exception& e) {  // invalid_argument, a loader's InputError, ...
      change.outcome = std::string("rejected: ") + e.what();
      changes_.push_back(change);
      return {{"ok", false},
              {"sequence", change.sequence},
              {"message", std::string("gains refused, the loop keeps its gains: ") + e.what()}};
    }
  }

  LoopControl& control_;
  const LogWriter& writer_;
  const SessionConfig& config_;
  mutable std::mutex mutex_;
  std::uint32_t sequence_ = 0;
  std::uint64_t trigger_serial_ = 0;
  std::vector<GainChange> changes_;
};

/// Stops the observer on every way out of run_session.
struct StopObserver {
  SessionObserver* observer = nullptr;
  ~StopObserver() {
    if (observer != nullptr) observer->stop();
  }
};
}  // namespace detail

/// Runs the session to its end (duration, stop request or overrun policy). `control` may be
/// shared with a signal handler (StopOnSignals).
template <HardwareInterface H, control::ControllerLike C>
SessionResult run_session(H& backend, C& controller, const sim::Reference& reference,
                          const SessionConfig& config, LoopControl& control) {
  // Configure-time work first: a refused fault, a bad setting, an absent device or peer throws
  // here, before anything is created on disk.
  FaultInjector<H> hardware(backend, config.faults, config.loop.period_s);
  hardware.watch_triggers(control.fault_trigger);
  hardware.configure();
  Supervisor supervisor(config.supervisor, config.plant, config.loop.period_s,
                        hardware.safe_voltage());
  SpscRing<LogRecord> records(config.ring_capacity);
  SpscRing<LogEvent> events(4096);
  hardware.activate();
  // From here the backend is active: whatever happens, it is deactivated (the valve safe, the
  // HIL session closed) when this function returns or throws.
  struct Deactivate {
    FaultInjector<H>& hardware;
    ~Deactivate() { hardware.deactivate(); }
  } deactivate{hardware};
  if (config.log_file.has_parent_path()) {
    std::filesystem::create_directories(config.log_file.parent_path());
  }
  LogWriter writer(config.log_file, config.header_json, records, events, config.loop.period_s);
  detail::ControlHandler handler(control, writer, config);
  std::optional<ControlServer> server;
  if (!config.control_socket.empty()) {
    server.emplace(config.control_socket, [&handler](const std::string& line) { return handler(line); });
  }
  std::optional<SpscRing<LogRecord>> scope;
  std::int64_t scope_stride = 1;
  if (config.observer) {
    scope.emplace(kScopeTapRecords);
    scope_stride = std::max<std::int64_t>(
        1, std::llround(1.0 / (config.observer->scope_rate_Hz() * config.loop.period_s)));
    writer.set_record_tap(*scope, scope_stride);
  }
  SessionResult result;
  writer.start();
  if (server) server->start();
  detail::StopObserver stop_observer;
  if (config.observer) {
    config.observer->start(SessionView{control, writer, *scope, scope_stride,
                                       config.loop.period_s, config.loop.last_tick, config.faults,
                                       [&handler](const std::string& line) { return handler(line); }});
    stop_observer.observer = config.observer.get();
  }
  if (config.on_started) config.on_started();
  std::thread loop_thread([&] {
    result.realtime = apply_realtime_options(config.realtime);
    if (config.on_warning) {
      for (const auto& w : result.realtime.warnings()) config.on_warning(w);
    }
    result.loop = run_loop(hardware, controller, reference, supervisor,
                           LogSink{records, events}, control, config.loop);
  });
  loop_thread.join();
  // The backend's end of the run before the log closes: a HIL plant's final packet reports the
  // last command's D/A output, which a free-running link knows only now.
  hardware.deactivate();
  if constexpr (requires { { backend.applied_voltage(std::int64_t{0}) } -> std::convertible_to<double>; }) {
    // Off the loop now: wait for room in the ring rather than lose a report (bounded: the
    // writer drains it every 2 ms; 10 s at most in all).
    const auto log_applied = [&](std::int64_t tick) {
      const double applied = backend.applied_voltage(tick);
      if (tick < 0 || applied != applied) return;  // NaN: not known
      const LogEvent e{tick, EventKind::kAppliedVoltage, 0, std::bit_cast<std::int64_t>(applied)};
      for (int attempt = 0; attempt < 10000 && !events.try_push(e); ++attempt) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    };
    if constexpr (requires { backend.late_applied_reports(); }) {
      for (const std::int64_t tick : backend.late_applied_reports()) log_applied(tick);
    }
    log_applied(result.loop.last_tick);
  }
  if (server) server->stop();
  if (config.observer) config.observer->stop();
  result.log_ok = writer.finish();
  result.log_error = writer.error();
  result.stats = writer.statistics();
  result.events = writer.events();
  result.gains = handler.gain_changes();
  // Where each accepted request landed: the loop logged the tick it applied (or refused) it.
  for (auto& change : result.gains) {
    if (change.outcome != "applied") continue;
    change.outcome = "not applied (the run ended first)";
    for (const LogEvent& e : result.events) {
      if (e.code != change.sequence) continue;
      if (e.kind == EventKind::kGainsApplied) {
        change.outcome = "applied";
        change.tick = e.tick;
      } else if (e.kind == EventKind::kGainsRefused) {
        change.outcome = "refused by the running controller (kept its gains)";
        change.tick = e.tick;
      }
    }
  }
  return result;
}

/// Installs SIGINT / SIGTERM handlers that ask `control`'s loop to stop (the handler only
/// stores atomics: async-signal-safe); the previous handlers come back on destruction.
class StopOnSignals {
 public:
  explicit StopOnSignals(LoopControl& control);
  ~StopOnSignals();
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;
};

}  // namespace hydrosteer::rt
