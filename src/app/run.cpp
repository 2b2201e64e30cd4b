#include "hydrosteer/app/run.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "hydrosteer/app/preflight.hpp"
#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/metrics.hpp"
#include "hydrosteer/analysis/reproduction.hpp"
#include "hydrosteer/io/comedi_rig.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/gains_file.hpp"
#include "hydrosteer/io/run_outputs.hpp"
#include "hydrosteer/io/runtime_config.hpp"
#include "hydrosteer/io/summary.hpp"
#include "hydrosteer/rt/comedi_backend.hpp"
#include "hydrosteer/rt/hil_backend.hpp"
#include "hydrosteer/rt/key_file.hpp"
#include "hydrosteer/rt/log_convert.hpp"
#include "hydrosteer/rt/panel.hpp"
#include "hydrosteer/rt/sim_backend.hpp"
#include "hydrosteer/version.hpp"

namespace hydrosteer::app {

namespace {

constexpr std::size_t kBytesPerKiB = 1024;
/// Instants the controller asks the plant for when the run has no end (--duration 0).
constexpr std::int64_t kUnboundedPeriods = std::int64_t{1} << 40;
/// The probe's duration when the request gives none, s.
constexpr double kDefaultProbeDuration_s = 10.0;

/// Everything resolved before a backend exists.
struct RunContext {
  const RunRequest& request;
  io::RuntimeConfig config;
  sim::Assembly assembly;  ///< the one scenario assembly (sim/assembly.hpp)
  control::AnyController controller;
  rt::SessionConfig session;
  RunResult result;
};

/// set-gains: a gains file as `tune` writes it ({"controllers": [...]}) or one controller
/// object ({"type": "pid", ...}); the entry for the running controller's type is taken and
/// checked by building a controller with it (every rule the constructor applies).
control::ControllerConfig validate_gains(const std::string& text, const std::string& source,
                                         std::string_view running_type,
                                         const sim::Assembly& assembly) {
  for (const auto& config :
       io::parse_gains_json(text, source, assembly.scenario().simulation.control_period_s,
                            io::GainsLayout::kListOrSingle)) {
    const std::string_view type = control::type_name(config);
    if (type != running_type) continue;
    (void)assembly.controller(config);  // every rule the constructor applies (invalid_argument)
    return config;
  }
  throw std::invalid_argument(fmt::format(
      "{}: no gains for the running controller type '{}' (a controller cannot change type "
      "while the loop runs)",
      source, running_type));
}

std::string percentile_text(const rt::Percentiles& p) {
  return fmt::format("p50 {:.1f} us, p99 {:.1f} us, p99.9 {:.1f} us, max {:.1f} us", p.p50_us,
                     p.p99_us, p.p999_us, p.max_us);
}

/// [runtime] with the request's OS options applied, each through its table row (the bounds
/// the loader checks the file against).
io::RuntimeSettings runtime_settings(const RunRequest& request, io::RuntimeSettings settings) {
  if (request.fifo_priority) {
    io::set_runtime_option(settings, "fifo_priority", *request.fifo_priority, "--fifo-priority");
  }
  if (request.cpu) io::set_runtime_option(settings, "cpu", *request.cpu, "--cpu");
  if (request.lock_memory) settings.lock_memory = true;
  if (!request.overrun_policy.empty()) {
    std::string policy = request.overrun_policy;  // the CLI also takes "stop-safely"
    std::replace(policy.begin(), policy.end(), '-', '_');
    io::set_runtime_option(settings, "overrun_policy", policy, "--overrun-policy");
  }
  return settings;
}

rt::RealtimeOptions realtime_options(const io::RuntimeSettings& s) {
  return {s.fifo_priority, s.cpu, s.lock_memory,
          static_cast<std::size_t>(s.prefault_stack_kib) * kBytesPerKiB};
}

/// The configuration with the request's options applied and checked; nothing is created.
io::RuntimeConfig load_config(const RunRequest& request) {
  io::RuntimeConfig config =
      io::load_runtime_config(request.config.empty() ? std::string("nominal") : request.config,
                              request.overrides);
  sim::Scenario& scenario = config.scenario;
  if (!request.controller.empty()) io::override_controller(scenario, request.controller);
  if (scenario.open_loop) {
    throw io::InputError({request.config}, "open_loop",
                         "hydrosteer run needs a controller ([controller] or --controller)");
  }
  if (request.backend == "sim" && scenario.simulation.integrator == sim::PlantIntegrator::kCvode) {
    throw io::InputError({request.config}, "simulation.integrator",
                         "the real-time sim backend steps the plant with 'rk4' or 'euler'; "
                         "'cvode' (the offline accuracy reference) is not linked into the loop");
  }
  if (request.duration_s > 0.0) {
    const double period = scenario.simulation.control_period_s;
    if (!sim::whole_periods(request.duration_s, period)) {
      throw io::InputError({"--duration"}, "",
                           fmt::format("{:g} s is not a whole number of control periods ({:g} s)",
                                       request.duration_s, period));
    }
    scenario.simulation.duration_s = request.duration_s;
  }
  // --duration 0 (until stopped): the reference and disturbance keep the scenario's horizon.
  for (std::size_t i = 0; i < request.faults.size(); ++i) {
    config.faults.push_back(io::parse_fault_option(request.faults[i], fmt::format("cli_{}", i + 1)));
  }
  if (config.faults.size() > rt::kMaxFaults) {
    throw io::InputError({"--fault"}, "", fmt::format("at most {} faults", rt::kMaxFaults));
  }
  config.runtime = runtime_settings(request, config.runtime);
  return config;
}

/// The log header: version, backend, controller, the resolved scenario and runtime tables,
/// the signal names.
std::string log_header(const RunRequest& request, const io::RuntimeConfig& config,
                       const control::AnyController& controller) {
  nlohmann::json header;
  header["format"] = "hydrosteer-rt-log-1";
  header["version"] = std::string(version());
  header["git_commit"] = std::string(git_commit());
  header["backend"] = request.backend;
  header["controller"] = std::string(control::type_name(controller));
  header["scenario"] = nlohmann::json::parse(io::settings_json(config.scenario));
  header["runtime"] = nlohmann::json::parse(io::runtime_settings_json(config));
  nlohmann::json names = nlohmann::json::array();
  for (const auto name : control::signal_names(controller)) names.push_back(std::string(name));
  header["signals"] = names;
  return header.dump();
}

/// The browser panel of the run (--panel), or none: what the page shows about the run (backend,
/// controller, the valve's voltage limit, the starting gains, the faults it may inject).
std::shared_ptr<rt::SessionObserver> make_panel(const RunRequest& request,
                                                const io::RuntimeConfig& config,
                                                const control::AnyController& controller,
                                                std::int64_t last_tick) {
  if (request.panel.empty()) return nullptr;
  rt::PanelOptions options;
  try {
    options.address = rt::parse_panel_address(request.panel, request.panel_allow_remote);
  } catch (const std::invalid_argument& e) {
    throw io::InputError({"--panel"}, "", e.what());
  }
  if (!(request.panel_wait_s >= 0.0 && request.panel_wait_s <= 3600.0)) {
    throw io::InputError({"--panel-wait"}, "", "must lie in [0, 3600] s");
  }
  options.wait_for_client_s = request.panel_wait_s;
  options.token_file =
      request.panel_token_file.empty() ? request.out_dir / "panel.token" : request.panel_token_file;
  const sim::Scenario& scenario = config.scenario;
  nlohmann::json faults = nlohmann::json::array();
  for (const auto& f : config.faults) {
    faults.push_back({{"name", f.name},
                      {"kind", std::string(rt::fault_kind_name(f.kind))},
                      {"start_s", f.start_s},
                      {"duration_s", f.duration_s}});
  }
  options.description = {
      {"backend", request.backend},
      {"controller", std::string(control::type_name(controller))},
      {"scenario", scenario.name},
      {"period_s", scenario.simulation.control_period_s},
      {"last_tick", last_tick},
      {"max_control_voltage_V", scenario.plant.valve.max_control_voltage_V},
      {"gains", nlohmann::json::parse(analysis::gains_json({scenario.controller})).dump(2)},
      {"faults", faults}};
  options.on_listening = request.on_started;
  return std::make_shared<rt::PanelServer>(std::move(options));
}

RunContext prepare_run(const RunRequest& request) {
  io::RuntimeConfig config = load_config(request);
  const sim::Scenario& scenario = config.scenario;
  std::optional<sim::Assembly> assembly;
  std::optional<control::AnyController> controller;
  try {
    // No reference integrator: the loop's process does not link CVODE (refused above).
    assembly.emplace(scenario, config.inputs);
    controller.emplace(assembly->controller());
  } catch (const std::invalid_argument& e) {
    throw assembly_refusal(scenario, io::KeyPositions(request.config), e.what());
  }
  const double period = scenario.simulation.control_period_s;
  const std::int64_t last_tick =
      request.duration_s == 0.0
          ? -1
          : static_cast<std::int64_t>(std::llround(scenario.simulation.duration_s / period));
  RunContext context{request, std::move(config), std::move(*assembly), std::move(*controller),
                     {}, {}};
  const io::RuntimeConfig& c = context.config;
  RunResult& r = context.result;
  r.backend = request.backend;
  r.controller = std::string(control::type_name(context.controller));
  r.period_s = period;
  r.last_tick = last_tick;
  r.overrun_policy = c.runtime.overrun_policy;
  r.socket = request.socket;

  rt::SessionConfig& s = context.session;
  s.loop = {period, last_tick, c.runtime.overrun_policy};
  s.realtime = realtime_options(c.runtime);
  s.supervisor = c.supervisor;
  s.plant = {scenario.plant.cylinder.stroke_m,
             scenario.plant.fluid.supply_pressure_Pa,
             {scenario.sensors.position.min_value, scenario.sensors.pressure1.min_value,
              scenario.sensors.pressure2.min_value},
             {scenario.sensors.position.max_value, scenario.sensors.pressure1.max_value,
              scenario.sensors.pressure2.max_value}};
  s.faults = c.faults;
  s.ring_capacity = static_cast<std::size_t>(c.runtime.log_ring_records);
  s.log_file = request.out_dir / "rt_log.bin";
  s.control_socket = request.socket;
  s.validate_gains = [running_type = r.controller, assembly = context.assembly](
                         const std::string& text, const std::string& source) {
    return validate_gains(text, source, running_type, assembly);
  };
  s.on_warning = request.on_warning;
  s.observer = make_panel(request, c, context.controller, last_tick);
  s.header_json = log_header(request, c, context.controller);
  s.on_started = [&request, line = run_started_text(r)] {
    if (request.on_started) request.on_started(line);
  };
  // Nothing is created here: the session creates the output directory once the backend is
  // configured and active, so a refused run (exit 2) leaves no --out behind.
  return context;
}

/// After the loop: converts the log (one replay through simulate's trace recorder and metrics
/// observer) and writes the outputs.
void finish_run(RunContext& context, sim::RunStatus plant_status,
                const std::optional<model::PlantState>& final_state) {
  RunResult& r = context.result;
  const rt::SessionResult& session = r.session;
  analysis::RunOutcome outcome;
  outcome.controller_name = r.controller;
  try {
    const rt::LogContents log = rt::read_log(context.session.log_file);
    sim::TraceRecorder trace(static_cast<std::int64_t>(log.records.size()),
                             control::signal_names(context.controller));
    analysis::MetricsObserver metrics;
    struct Both {
      sim::TraceRecorder& trace;
      analysis::MetricsObserver& metrics;
      void on_tick(const sim::TickRecord& t, std::span<const double> s) noexcept {
        trace.on_tick(t, s);
        metrics.on_tick(t, s);
      }
    } both{trace, metrics};
    rt::replay(log.records, both);
    outcome.metrics = metrics.result();
    outcome.trace.emplace(std::move(trace));
    // A run with a planned end that stopped before it (a signal, `ctl stop`, the overrun
    // policy) was interrupted, whatever the plant did meanwhile.
    const bool interrupted = context.session.loop.last_tick >= 0 &&
                             session.loop.last_tick < context.session.loop.last_tick &&
                             session.loop.stop_reason != rt::StopReason::kDurationReached;
    outcome.result.status = plant_status == sim::RunStatus::kCompleted && interrupted
                                ? sim::RunStatus::kInterrupted
                                : plant_status;
    outcome.result.ticks_recorded = static_cast<std::int64_t>(log.records.size());
    outcome.result.stop_time_s =
        log.records.empty() ? 0.0 : static_cast<double>(log.records.back().tick) * r.period_s;
    if (final_state) outcome.result.final_state = *final_state;
    r.stop_time_s = outcome.result.stop_time_s;
    r.status = outcome.result.status;
    const io::RuntimeConfig& config = context.config;
    rt::RunDescription description{std::string(version()),
                                   std::string(git_commit()),
                                   r.backend,
                                   r.controller,
                                   r.period_s,
                                   r.last_tick < 0 ? -1 : r.last_tick + 1,
                                   config.runtime.overrun_policy,
                                   config.faults,
                                   session.realtime};
    std::vector<io::ExtraOutput> extra{
        {"rt_stats.json",
         rt::rt_stats_json(description, session.loop, session.stats, session.events, session.gains)},
        {"rt_trace.csv", rt::rt_trace_csv(log.records, r.period_s)}};
    r.files = io::write_run_outputs(context.request.out_dir, config.scenario, outcome,
                                    context.request.mat_version, extra);
    r.outputs_written = true;
  } catch (const io::OutputError&) {
    throw;
  } catch (const std::runtime_error& e) {
    r.code = ExitCode::kRunFailed;
    r.error = fmt::format("the log could not be converted: {}", e.what());
    return;
  }
  r.files.push_back(context.session.log_file);
  if (session.loop.records_lost > 0 || !session.log_ok) {
    r.code = ExitCode::kRunFailed;
    r.error = fmt::format("{} log records lost{}{}", session.loop.records_lost,
                          session.log_ok ? "" : "; ", session.log_error);
    return;
  }
  r.code = r.status == sim::RunStatus::kCompleted ? ExitCode::kOk : ExitCode::kRunFailed;
}

/// Runs the session on `backend`, then finish_run.
template <rt::HardwareInterface H>
void execute(RunContext& context, H& backend, sim::RunStatus (*plant_status)(const H&) = nullptr,
             std::optional<model::PlantState> (*final_state)(const H&) = nullptr) {
  rt::LoopControl control;
  std::optional<rt::StopOnSignals> signals;
  if (context.request.stop_on_signals) signals.emplace(control);
  context.result.session = std::visit(
      [&](auto& controller) {
        return rt::run_session(backend, controller, context.assembly.reference(), context.session,
                               control);
      },
      context.controller);
  signals.reset();
  finish_run(context, plant_status ? plant_status(backend) : sim::RunStatus::kCompleted,
             final_state ? final_state(backend) : std::nullopt);
}

/// The simulator `simulate` builds for this scenario (the sim backend's plant), from the
/// scenario's assembly. With `supply_fraction` < 1 the supply pressure is scaled (the
/// supply_loss fault's plant; same reference, disturbance and sensors).
sim::Simulator build_simulator(const RunContext& context, double supply_fraction = 1.0) {
  if (supply_fraction == 1.0) return context.assembly.simulator();
  sim::Scenario faulted = context.config.scenario;
  faulted.plant.fluid.supply_pressure_Pa *= supply_fraction;
  return sim::Assembly(faulted, context.config.inputs).simulator();
}

void run_sim(RunContext& context) {
  std::optional<sim::Simulator> supply_loss;
  for (const auto& f : context.config.faults) {
    if (const auto* s = std::get_if<rt::SupplyLossFault>(&f.kind)) {
      supply_loss.emplace(build_simulator(context, s->remaining_fraction));
      break;
    }
  }
  rt::SimBackend backend(build_simulator(context), std::move(supply_loss));
  execute<rt::SimBackend>(
      context, backend, [](const rt::SimBackend& b) { return b.plant_status(); },
      [](const rt::SimBackend& b) { return std::optional<model::PlantState>(b.state()); });
}

void run_hil(RunContext& context) {
  const RunRequest& request = context.request;
  if (request.connect.empty() || request.key.empty()) {
    throw io::InputError({"--backend hil"}, "",
                         "needs --connect ADDR:PORT (where plant-server listens) and --key FILE "
                         "(hydrosteer keygen)");
  }
  const rt::PreSharedKey key = rt::read_key_file(request.key);
  rt::HilBackendOptions options;
  options.plant = rt::parse_endpoint(request.connect);
  options.mode = request.hil_mode == "lockstep" ? rt::HilMode::kLockstep : rt::HilMode::kFree;
  options.control_period_s = context.session.loop.period_s;
  options.period_count =
      context.session.loop.last_tick < 0 ? kUnboundedPeriods : context.session.loop.last_tick;
  // The backend flags the link lost where the supervisor's dropout rule acts.
  options.max_stale_ticks =
      static_cast<std::uint32_t>(std::max(1, context.config.supervisor.max_stale_ticks));
  options.reply_window_periods = request.hil_reply_window;
  rt::HilBackend backend(key, options);
  execute<rt::HilBackend>(context, backend, [](const rt::HilBackend& b) {
    return b.plant_stopped() ? sim::RunStatus::kDiverged : sim::RunStatus::kCompleted;
  });
}

void run_comedi(RunContext& context) {
  if (context.request.rig.empty()) {
    throw io::InputError({"--backend comedi"}, "",
                         "needs --rig FILE: the channel, range and calibration map "
                         "(e.g. rigs/paper_pci1723.toml; docs/realtime.md)");
  }
  const rt::ComediRig rig = io::load_comedi_rig(context.request.rig);
  rt::ComediBackend backend(rig, context.session.loop.period_s);
  execute<rt::ComediBackend>(context, backend);
}

}  // namespace

RunResult run_realtime(const RunRequest& request) {
  if (request.backend != "sim" && request.backend != "hil" && request.backend != "comedi") {
    throw io::InputError({"--backend"}, "",
                         fmt::format("'{}': valid: sim, hil, comedi", request.backend));
  }
  try {
    RunContext context = prepare_run(request);
    if (request.backend == "hil") {
      run_hil(context);
    } else if (request.backend == "comedi") {
      run_comedi(context);
    } else {
      run_sim(context);
    }
    return std::move(context.result);
  } catch (const io::InputError&) {
    throw;
  } catch (const io::OutputError&) {
    throw;
  } catch (const std::invalid_argument& e) {  // a backend or fault refused at configure time
    throw io::InputError({}, "", e.what());
  } catch (const rt::KeyFileError&) {
    throw;
  } catch (const std::runtime_error& e) {  // log file, socket
    throw io::OutputError(e.what());
  }
}

std::string run_started_text(const RunResult& r) {
  return fmt::format(
      "run        backend {}, controller {}, T = {:g} s, {}{}; Ctrl-C stops cleanly", r.backend,
      r.controller, r.period_s,
      r.last_tick < 0 ? std::string("until stopped") : fmt::format("{} ticks", r.last_tick + 1),
      r.socket.empty() ? "" : fmt::format("; control socket {}", r.socket.string()));
}

std::string run_text(const RunResult& r) {
  const rt::SessionResult& session = r.session;
  const rt::RunStatistics& s = session.stats;
  std::string text;
  text += fmt::format("stop       {} after {} ticks at t = {:g} s\n",
                      rt::stop_reason_name(session.loop.stop_reason), session.loop.ticks_run,
                      r.stop_time_s);
  text += fmt::format("ticks      {} run, {} overruns ({} policy), {} skipped\n",
                      session.loop.ticks_run, session.loop.overruns,
                      rt::policy_name(r.overrun_policy), session.loop.skipped_ticks);
  text += fmt::format("log        {} records written, {} lost\n", s.records_written,
                      session.loop.records_lost);
  text += fmt::format("wake-up    {}\n", percentile_text(s.wakeup_latency));
  text += fmt::format("jitter     {}\n", percentile_text(s.period_jitter));
  text += fmt::format("TET        {}\n", percentile_text(s.tet));
  text += fmt::format("controller {}\n", percentile_text(s.controller_tet));
  std::string faults;
  for (const auto& e : session.events) {
    if (e.kind == rt::EventKind::kFaultLatched) {
      faults += fmt::format("{}latched {} at tick {}", faults.empty() ? "" : "; ",
                            rt::reason_name(e.code), e.tick);
    } else if (e.kind == rt::EventKind::kFaultCleared) {
      faults += fmt::format("{}cleared at tick {}", faults.empty() ? "" : "; ", e.tick);
    }
  }
  text += fmt::format("supervisor {}\n", faults.empty() ? "no fault" : faults);
  for (const auto& f : r.files) text += fmt::format("wrote      {}\n", f.string());
  return text;
}

ProbeResult run_probe(const RunRequest& request) {
  const io::RuntimeConfig config =
      io::load_runtime_config(request.config.empty() ? std::string("nominal") : request.config,
                              request.overrides);
  ProbeResult r;
  r.period_s = config.scenario.simulation.control_period_s;
  const double duration = request.duration_s > 0.0 ? request.duration_s : kDefaultProbeDuration_s;
  r.ticks = static_cast<std::int64_t>(std::llround(duration / r.period_s));
  if (request.on_started) {
    request.on_started(fmt::format(
        "probe      bare clock_nanosleep(TIMER_ABSTIME), T = {:g} s, {} ticks", r.period_s,
        r.ticks));
  }
  r.probe = rt::run_probe(r.period_s, r.ticks,
                          realtime_options(runtime_settings(request, config.runtime)));
  if (request.on_warning) {
    for (const auto& w : r.probe.realtime.warnings()) request.on_warning(w);
  }
  return r;
}

std::string probe_text(const ProbeResult& r) {
  return fmt::format("wake-up    {}\njitter     {}\n", percentile_text(r.probe.wakeup_latency),
                     percentile_text(r.probe.period_jitter));
}

}  // namespace hydrosteer::app
