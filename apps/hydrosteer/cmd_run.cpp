// `hydrosteer run`: the controller in the real-time loop against a backend (sim | hil | comedi).
#include <iostream>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "commands.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/comedi_rig.hpp"
#include "hydrosteer/rt/comedi_backend.hpp"
#include "hydrosteer/rt/hil_backend.hpp"
#include "hydrosteer/rt/key_file.hpp"
#include "hydrosteer/rt/sim_backend.hpp"
#include "realtime_run.hpp"

namespace hydrosteer::cli {

namespace {

struct RunCliOptions {
  RunRequest request;
  std::vector<std::string> sets;
  bool probe = false;
  bool mat73 = false;
  int fifo_priority = -1;
  int cpu = -2;
};

bool has_supply_loss(const std::vector<rt::FaultSpec>& faults, double& fraction) {
  for (const auto& f : faults) {
    if (const auto* s = std::get_if<rt::SupplyLossFault>(&f.kind)) {
      fraction = s->remaining_fraction;
      return true;
    }
  }
  return false;
}

int run_sim(RunContext& context) {
  double fraction = 1.0;
  std::optional<sim::Simulator> supply_loss;
  if (has_supply_loss(context.config.faults, fraction)) {
    supply_loss.emplace(build_simulator(context, fraction));
  }
  rt::SimBackend backend(build_simulator(context), std::move(supply_loss));
  return execute_run<rt::SimBackend>(
      context, backend, [](const rt::SimBackend& b) { return b.plant_status(); },
      [](const rt::SimBackend& b) { return std::optional<model::PlantState>(b.state()); });
}

/// Instants the controller asks the plant for when the run has no end (--duration 0).
constexpr std::int64_t kUnboundedPeriods = std::int64_t{1} << 40;

int run_hil(RunContext& context) {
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
  return execute_run<rt::HilBackend>(context, backend, [](const rt::HilBackend& b) {
    return b.plant_stopped() ? sim::RunStatus::kDiverged : sim::RunStatus::kCompleted;
  });
}

int run_comedi(RunContext& context) {
  if (context.request.rig.empty()) {
    throw io::InputError({"--backend comedi"}, "",
                         "needs --rig FILE: the channel, range and calibration map "
                         "(e.g. rigs/paper_pci1723.toml; docs/realtime.md)");
  }
  const rt::ComediRig rig = io::load_comedi_rig(context.request.rig);
  rt::ComediBackend backend(rig, context.session.loop.period_s);
  return execute_run<rt::ComediBackend>(context, backend);
}

int run_command(RunCliOptions& options) {
  RunRequest& request = options.request;
  request.overrides = parse_overrides(options.sets);
  request.mat_version = options.mat73 ? io::MatVersion::kV73 : io::MatVersion::kV5;
  if (options.fifo_priority >= 0) request.fifo_priority = options.fifo_priority;
  if (options.cpu >= -1) request.cpu = options.cpu;
  if (options.probe) return run_probe_command(request);
  RunContext context = prepare_run(request);
  if (request.backend == "hil") return run_hil(context);
  if (request.backend == "comedi") return run_comedi(context);
  return run_sim(context);
}

}  // namespace

void register_run(CLI::App& app) {
  auto options = std::make_shared<RunCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run the scenario's controller in the fixed-rate real-time loop against a backend, "
      "supervised and logged; writes DIR/trace.csv, trace.mat, summary.json (as simulate), "
      "rt_stats.json, rt_trace.csv and the raw log rt_log.bin. docs/realtime.md.");
  RunRequest& r = options->request;
  add_scenario_options(*cmd, r.config, options->sets);  // the file may hold [runtime],
                                                       // [supervisor], [faults.NAME]
  cmd->add_option("--backend", r.backend, "sim (plant in-process), hil or comedi")
      ->check(CLI::IsMember({"sim", "hil", "comedi"}))
      ->capture_default_str();
  cmd->add_option("--duration", r.duration_s,
                  "Run time in s (a whole number of periods); 0: until stopped; default: the "
                  "scenario's simulation.duration_s");
  cmd->add_option("--out", r.out_dir, "Output directory (created if missing)")
      ->capture_default_str();
  cmd->add_option("--controller", r.controller, "Replace the scenario's controller by this type");
  cmd->add_option("--connect", r.connect,
                  "hil: the plant-server's IPv4 address:port, e.g. 127.0.0.1:47000");
  cmd->add_option("--key", r.key, "hil: the pre-shared key file (hydrosteer keygen), mode 0600");
  cmd->add_option("--hil-mode", r.hil_mode,
                  "hil: lockstep (the plant advances one period per command; equals simulate "
                  "bit for bit) or free (both sides keep their own clocks)")
      ->check(CLI::IsMember({"lockstep", "free"}))
      ->capture_default_str();
  cmd->add_option("--hil-reply-window", r.hil_reply_window,
                  "hil: how long after its due time a tick waits for the plant, in control "
                  "periods (a lost or late packet costs one stale tick, never more); lockstep "
                  "reproduces simulate bit for bit when every answer comes within it (e.g. 1000 "
                  "on a loaded host)")
      ->check(CLI::Range(1.0e-3, 1.0e6))
      ->capture_default_str();
  cmd->add_option("--rig", r.rig,
                  "comedi: the rig file (device, channels, ranges, calibration), e.g. "
                  "rigs/paper_pci1723.toml");
  cmd->add_option("--socket", r.socket,
                  "Listen for `hydrosteer ctl` on this Unix-domain socket path");
  cmd->add_option("--fault", r.faults,
                  "Inject a fault: KIND[:key=value,...], e.g. "
                  "sensor_nan:channel=position,start_s=2,duration_s=0.1 (repeatable; kinds and "
                  "keys as in [faults.NAME])");
  cmd->add_option("--fifo-priority", options->fifo_priority,
                  "SCHED_FIFO priority 1..99 of the loop thread (0: SCHED_OTHER)");
  cmd->add_option("--cpu", options->cpu, "Pin the loop thread to this CPU (-1: no affinity)");
  cmd->add_flag("--lock-memory", r.lock_memory, "mlockall the process");
  cmd->add_option("--overrun-policy", r.overrun_policy, "continue, skip or stop_safely");
  cmd->add_flag("--probe", options->probe,
                "Run only the bare clock_nanosleep probe (platform wake-up latency) for "
                "--duration s (default 10) and print its percentiles");
  cmd->add_flag("--mat73", options->mat73, "Write trace.mat as MATLAB 7.3 (HDF5)");
  cmd->footer(kExitCodeHelp);
  cmd->callback([options] {
    int code = kExitOk;
    try {
      code = run_command(*options);
    } catch (const io::InputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      code = kExitInvalidInput;
    } catch (const io::OutputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      code = kExitInvalidInput;
    } catch (const std::invalid_argument& e) {  // a backend or fault refused at configure time
      std::cerr << "error: " << e.what() << "\n";
      code = kExitInvalidInput;
    } catch (const std::runtime_error& e) {  // log file, socket
      std::cerr << "error: " << e.what() << "\n";
      code = kExitInvalidInput;
    }
    finish(code);
  });
}

}  // namespace hydrosteer::cli
