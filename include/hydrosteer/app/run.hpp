#pragma once
/// \file
/// The `hydrosteer run` pipeline: the scenario's controller in the fixed-rate real-time loop
/// (rt::run_session) against a backend, supervised and logged, then the log converted into the
/// outputs `simulate` writes (trace.csv, trace.mat, summary.json: one replay of the log through
/// the same trace recorder and metrics observer) and the runtime's own (rt_stats.json,
/// rt_trace.csv, the raw rt_log.bin). Backends: "sim" (the scenario's simulator, the one
/// sim::Assembly builds), "hil" (a plant-server over the authenticated UDP link) and "comedi"
/// (a DAQ card, through a rig file). Also the bare clock_nanosleep probe (`run --probe`).

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hydrosteer/app/exit_code.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/trace_writers.hpp"
#include "hydrosteer/rt/probe.hpp"
#include "hydrosteer/rt/session.hpp"

namespace hydrosteer::app {

struct RunRequest {
  std::string config;              ///< file, "-" (stdin) or built-in name; empty: "nominal"
  std::vector<io::ScenarioOverride> overrides;  ///< `--set`, applied in order
  std::filesystem::path out_dir = "out/run";
  std::string controller;          ///< empty: the scenario's
  std::string backend = "sim";     ///< sim | hil | comedi
  double duration_s = -1.0;        ///< < 0: the scenario's duration; 0: until stopped
  std::filesystem::path socket;    ///< empty: no control socket
  std::vector<std::string> faults; ///< `--fault` options, KIND[:key=value,...]
  io::MatVersion mat_version = io::MatVersion::kV5;
  std::optional<int> fifo_priority;  ///< replaces [runtime] fifo_priority
  std::optional<int> cpu;            ///< replaces [runtime] cpu
  bool lock_memory = false;
  std::string overrun_policy;      ///< empty: the config's; continue | skip | stop_safely
  // hil backend
  std::string connect;             ///< plant-server address, e.g. 127.0.0.1:47000
  std::filesystem::path key;       ///< pre-shared key file (hydrosteer keygen)
  std::string hil_mode = "free";   ///< lockstep | free
  double hil_reply_window = 0.5;   ///< control periods a tick waits for the plant (lockstep)
  // comedi backend
  std::filesystem::path rig;       ///< rig file (channels, ranges, calibration)
  // the browser panel (rt/panel.hpp; docs/realtime.md "The browser panel")
  std::string panel;               ///< HOST:PORT to serve it on (port 0: any free); empty: none
  bool panel_allow_remote = false; ///< allow a HOST other than 127.0.0.1
  double panel_wait_s = 0.0;       ///< wait up to this long for a browser before the loop starts
  /// Where the panel's token goes (mode 0600, removed when the run ends); empty:
  /// OUT/panel.token.
  std::filesystem::path panel_token_file;
  /// SIGINT and SIGTERM stop the loop cleanly while it runs (rt::StopOnSignals).
  bool stop_on_signals = true;
  /// Called once the loop runs (and the socket listens): backend, controller, period, ticks;
  /// before it, with --panel, once with the panel's "panel      http://...?token=..." line.
  std::function<void(const std::string&)> on_started = {};
  /// Each refused OS option (SCHED_FIFO, mlockall, ...), from the loop thread.
  std::function<void(const std::string&)> on_warning = {};
};

struct RunResult {
  /// kOk; kRunFailed when the plant stopped, the run was interrupted before its planned end
  /// (a signal, `ctl stop`, the overrun policy), log records were lost or the log could not
  /// be converted (`error` says which).
  ExitCode code = ExitCode::kOk;
  std::string backend;
  std::string controller;          ///< the running controller's type name
  double period_s = 0.0;
  std::int64_t last_tick = -1;     ///< -1: until stopped
  rt::OverrunPolicy overrun_policy = rt::OverrunPolicy::kContinue;
  std::filesystem::path socket;    ///< the control socket, or empty
  rt::SessionResult session;
  /// The outputs were written (false: the log could not be converted, `error` says why).
  bool outputs_written = false;
  double stop_time_s = 0.0;
  /// How the run ended as summary.json says (kInterrupted: stopped before its planned end).
  sim::RunStatus status = sim::RunStatus::kCompleted;
  std::vector<std::filesystem::path> files;  ///< the outputs, then the raw log
  std::string error;               ///< why the code is kRunFailed, or ""
};

/// Throws io::InputError for any invalid input and io::OutputError for an output directory that
/// cannot be made or written; a backend, fault or socket refused at configure time is an
/// io::InputError too. Nothing is created before the backend is configured and active (the
/// session creates the output directory), so a refused run leaves no output behind.
[[nodiscard]] RunResult run_realtime(const RunRequest& request);

/// The lines `run` prints after the loop: stop, ticks, log, latencies, supervisor, files.
[[nodiscard]] std::string run_text(const RunResult& result);

/// The "run ..." line printed when the loop starts.
[[nodiscard]] std::string run_started_text(const RunResult& result);

struct ProbeResult {
  double period_s = 0.0;
  std::int64_t ticks = 0;
  rt::ProbeResult probe;
};

/// `run --probe`: the bare clock_nanosleep probe at the scenario's period for the request's
/// duration (default 10 s), with its OS options. `on_started` gets the "probe ..." line.
[[nodiscard]] ProbeResult run_probe(const RunRequest& request);

/// The lines `run --probe` prints after the probe.
[[nodiscard]] std::string probe_text(const ProbeResult& result);

}  // namespace hydrosteer::app
