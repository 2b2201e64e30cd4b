#include "realtime_run.hpp"

#include <cmath>
#include <system_error>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/gains_file.hpp"
#include "hydrosteer/io/run_outputs.hpp"
#include "hydrosteer/analysis/metrics.hpp"
#include "hydrosteer/app/scenario_runner.hpp"
#include "hydrosteer/io/summary.hpp"
#include "hydrosteer/rt/log_convert.hpp"
#include "hydrosteer/rt/probe.hpp"
#include "hydrosteer/version.hpp"

namespace hydrosteer::cli {

namespace {

constexpr std::size_t kBytesPerKiB = 1024;

rt::OverrunPolicy parse_policy(const std::string& name) {
  if (name == "continue") return rt::OverrunPolicy::kContinue;
  if (name == "skip") return rt::OverrunPolicy::kSkip;
  if (name == "stop_safely" || name == "stop-safely") return rt::OverrunPolicy::kStopSafely;
  throw io::InputError({"--overrun-policy"}, "",
                       fmt::format("'{}': valid: continue, skip, stop_safely", name));
}

/// set-gains: a gains file as `tune` writes it ({"controllers": [...]}) or one controller
/// object ({"type": "pid", ...}); the entry for the running controller's type is taken and
/// checked by building a controller with it (every rule the constructor applies).
control::ControllerConfig validate_gains(const std::string& text, const std::string& source,
                                         std::string_view running_type,
                                         const sim::Assembly& assembly) {
  for (const auto& config :
       io::parse_gains_json(text, source, assembly.scenario().simulation.control_period_s,
                            io::GainsLayout::kListOrSingle)) {
    const std::string_view type =
        std::visit([](const auto& g) { return std::string_view(g.kTypeName); }, config);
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

}  // namespace

sim::Simulator build_simulator(const RunContext& context, double supply_fraction) {
  if (supply_fraction == 1.0) return context.assembly.simulator();
  sim::Scenario faulted = context.config.scenario;
  faulted.plant.fluid.supply_pressure_Pa *= supply_fraction;
  return sim::Assembly(faulted, context.config.inputs).simulator();
}

RunContext prepare_run(const RunRequest& request) {
  io::RuntimeConfig config =
      io::load_runtime_config(request.config.empty() ? std::string("nominal") : request.config,
                              request.overrides);
  sim::Scenario& scenario = config.scenario;
  if (!request.controller.empty()) io::override_controller(scenario, request.controller);
  if (scenario.open_loop) {
    throw io::InputError({request.config}, "open_loop",
                         "hydrosteer run needs a controller ([controller] or --controller)");
  }
  const double period = scenario.simulation.control_period_s;
  if (request.backend == "sim" && scenario.simulation.integrator == sim::PlantIntegrator::kCvode) {
    throw io::InputError({request.config}, "simulation.integrator",
                         "the real-time sim backend steps the plant with 'rk4' or 'euler'; "
                         "'cvode' (the offline accuracy reference) is not linked into the loop");
  }
  if (request.duration_s > 0.0) {
    const double periods = request.duration_s / period;
    if (std::abs(periods - std::round(periods)) > 1.0e-6 * periods) {
      throw io::InputError({"--duration"}, "",
                           fmt::format("{:g} s is not a whole number of control periods ({:g} s)",
                                       request.duration_s, period));
    }
    scenario.simulation.duration_s = request.duration_s;
  } else if (request.duration_s == 0.0 && request.backend == "sim") {
    // Until stopped: the reference and disturbance are drawn over a long horizon.
  }
  for (std::size_t i = 0; i < request.faults.size(); ++i) {
    config.faults.push_back(io::parse_fault_option(request.faults[i], fmt::format("cli_{}", i + 1)));
  }
  if (config.faults.size() > rt::kMaxFaults) {
    throw io::InputError({"--fault"}, "", fmt::format("at most {} faults", rt::kMaxFaults));
  }
  if (request.fifo_priority) config.runtime.fifo_priority = *request.fifo_priority;
  if (request.cpu) config.runtime.cpu = *request.cpu;
  if (request.lock_memory) config.runtime.lock_memory = true;
  if (!request.overrun_policy.empty()) {
    config.runtime.overrun_policy = parse_policy(request.overrun_policy);
  }
  if (config.runtime.fifo_priority < 0 || config.runtime.fifo_priority > 99) {
    throw io::InputError({"--fifo-priority"}, "", "must lie in [0, 99]");
  }

  std::optional<sim::Assembly> assembly;
  std::optional<control::AnyController> controller;
  try {
    // No reference integrator: the loop's process does not link CVODE (refused above).
    assembly.emplace(scenario, config.inputs);
    controller.emplace(assembly->controller());
  } catch (const std::invalid_argument& e) {
    throw io::InputError({scenario.name}, "controller", e.what());
  }
  RunContext context{request, config, std::move(*assembly), std::move(*controller), {}};
  const std::int64_t last_tick =
      request.duration_s == 0.0 ? -1
                                : static_cast<std::int64_t>(
                                      std::llround(scenario.simulation.duration_s / period));

  rt::SessionConfig& s = context.session;
  s.loop = {period, last_tick, config.runtime.overrun_policy};
  s.realtime = {config.runtime.fifo_priority, config.runtime.cpu, config.runtime.lock_memory,
                static_cast<std::size_t>(config.runtime.prefault_stack_kib) * kBytesPerKiB};
  s.supervisor = config.supervisor;
  s.plant = {scenario.plant.cylinder.stroke_m,
             scenario.plant.fluid.supply_pressure_Pa,
             {scenario.sensors.position.min_value, scenario.sensors.pressure1.min_value,
              scenario.sensors.pressure2.min_value},
             {scenario.sensors.position.max_value, scenario.sensors.pressure1.max_value,
              scenario.sensors.pressure2.max_value}};
  s.faults = config.faults;
  s.ring_capacity = static_cast<std::size_t>(config.runtime.log_ring_records);
  s.log_file = request.out_dir / "rt_log.bin";
  s.control_socket = request.socket;
  const std::string running_type(control::type_name(context.controller));
  s.validate_gains = [running_type, assembly = context.assembly](const std::string& text,
                                                                 const std::string& source) {
    return validate_gains(text, source, running_type, assembly);
  };
  s.on_warning = [](const std::string& warning) { std::cerr << warning << "\n"; };
  nlohmann::json header;
  header["format"] = "hydrosteer-rt-log-1";
  header["version"] = std::string(version());
  header["git_commit"] = std::string(git_commit());
  header["backend"] = request.backend;
  header["controller"] = running_type;
  header["scenario"] = nlohmann::json::parse(io::settings_json(scenario));
  header["runtime"] = nlohmann::json::parse(io::runtime_settings_json(config));
  nlohmann::json names = nlohmann::json::array();
  for (const auto name : control::signal_names(context.controller)) names.push_back(std::string(name));
  header["signals"] = names;
  s.header_json = header.dump();
  const std::string socket_text =
      request.socket.empty() ? "" : fmt::format("; control socket {}", request.socket.string());
  s.on_started = [backend = request.backend, running_type, period, last_tick, socket_text] {
    std::cout << fmt::format(
                     "run        backend {}, controller {}, T = {:g} s, {}{}; Ctrl-C stops "
                     "cleanly\n",
                     backend, running_type, period,
                     last_tick < 0 ? std::string("until stopped")
                                   : fmt::format("{} ticks", last_tick + 1),
                     socket_text)
              << std::flush;
  };
  std::error_code ec;
  std::filesystem::create_directories(request.out_dir, ec);
  if (ec) {
    throw io::OutputError(
        fmt::format("cannot create directory {}: {}", request.out_dir.string(), ec.message()));
  }
  return context;
}

int finish_run(const RunContext& context, const rt::SessionResult& session,
               sim::RunStatus plant_status, const std::optional<model::PlantState>& final_state) {
  const io::RuntimeConfig& config = context.config;
  const double period = context.session.loop.period_s;
  std::vector<std::filesystem::path> files;
  analysis::RunOutcome outcome;
  outcome.controller_name = std::string(control::type_name(context.controller));
  std::string message;
  try {
    const rt::LogContents log = rt::read_log(context.session.log_file);
    // The trace and the metrics exactly as simulate records them (one replay, two observers).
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
    outcome.result.status = plant_status;
    outcome.result.ticks_recorded = static_cast<std::int64_t>(log.records.size());
    outcome.result.stop_time_s =
        log.records.empty() ? 0.0 : static_cast<double>(log.records.back().tick) * period;
    if (final_state) outcome.result.final_state = *final_state;
    message = fmt::format("{} after {} ticks at t = {:g} s",
                                  rt::stop_reason_name(session.loop.stop_reason),
                                  session.loop.ticks_run, outcome.result.stop_time_s);
    rt::RunDescription description{std::string(version()),
                                   std::string(git_commit()),
                                   context.request.backend,
                                   outcome.controller_name,
                                   period,
                                   context.session.loop.last_tick < 0
                                       ? -1
                                       : context.session.loop.last_tick + 1,
                                   config.runtime.overrun_policy,
                                   config.faults,
                                   session.realtime};
    std::vector<io::ExtraOutput> extra{
        {"rt_stats.json",
         rt::rt_stats_json(description, session.loop, session.stats, session.events, session.gains)},
        {"rt_trace.csv", rt::rt_trace_csv(log.records, period)}};
    files = io::write_run_outputs(context.request.out_dir, config.scenario, outcome,
                                  context.request.mat_version, extra);
  } catch (const io::OutputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitInvalidInput;
  } catch (const std::runtime_error& e) {
    std::cerr << "error: the log could not be converted: " << e.what() << "\n";
    return kExitRunFailed;
  }
  const rt::RunStatistics& s = session.stats;
  std::cout << fmt::format("stop       {}\n", message);
  std::cout << fmt::format("ticks      {} run, {} overruns ({} policy), {} skipped\n",
                           session.loop.ticks_run, session.loop.overruns,
                           rt::policy_name(config.runtime.overrun_policy),
                           session.loop.skipped_ticks);
  std::cout << fmt::format("log        {} records written, {} lost\n", s.records_written,
                           session.loop.records_lost);
  std::cout << fmt::format("wake-up    {}\n", percentile_text(s.wakeup_latency));
  std::cout << fmt::format("jitter     {}\n", percentile_text(s.period_jitter));
  std::cout << fmt::format("TET        {}\n", percentile_text(s.tet));
  std::cout << fmt::format("controller {}\n", percentile_text(s.controller_tet));
  std::string faults;
  for (const auto& e : session.events) {
    if (e.kind == rt::EventKind::kFaultLatched) {
      faults += fmt::format("{}latched {} at tick {}", faults.empty() ? "" : "; ",
                            rt::reason_name(e.code), e.tick);
    } else if (e.kind == rt::EventKind::kFaultCleared) {
      faults += fmt::format("{}cleared at tick {}", faults.empty() ? "" : "; ", e.tick);
    }
  }
  std::cout << fmt::format("supervisor {}\n", faults.empty() ? "no fault" : faults);
  for (const auto& f : files) std::cout << fmt::format("wrote      {}\n", f.string());
  std::cout << fmt::format("wrote      {}\n", context.session.log_file.string());
  if (session.loop.records_lost > 0 || !session.log_ok) {
    std::cerr << fmt::format("error: {} log records lost{}{}\n", session.loop.records_lost,
                             session.log_ok ? "" : "; ", session.log_error);
    return kExitRunFailed;
  }
  return plant_status == sim::RunStatus::kCompleted ? kExitOk : kExitRunFailed;
}

int run_probe_command(const RunRequest& request) {
  const io::RuntimeConfig config =
      io::load_runtime_config(request.config.empty() ? std::string("nominal") : request.config,
                              request.overrides);
  const double period = config.scenario.simulation.control_period_s;
  const double duration = request.duration_s > 0.0 ? request.duration_s : 10.0;
  const auto ticks = static_cast<std::int64_t>(std::llround(duration / period));
  rt::RealtimeOptions options{request.fifo_priority.value_or(config.runtime.fifo_priority),
                              request.cpu.value_or(config.runtime.cpu),
                              request.lock_memory || config.runtime.lock_memory,
                              static_cast<std::size_t>(config.runtime.prefault_stack_kib) *
                                  kBytesPerKiB};
  std::cout << fmt::format("probe      bare clock_nanosleep(TIMER_ABSTIME), T = {:g} s, {} ticks\n",
                           period, ticks)
            << std::flush;
  const rt::ProbeResult r = rt::run_probe(period, ticks, options);
  for (const auto& w : r.realtime.warnings()) std::cerr << w << "\n";
  std::cout << fmt::format("wake-up    {}\n", percentile_text(r.wakeup_latency));
  std::cout << fmt::format("jitter     {}\n", percentile_text(r.period_jitter));
  return kExitOk;
}

}  // namespace hydrosteer::cli
