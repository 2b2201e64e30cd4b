// `hydrosteer run`: the controller in the real-time loop against a backend (sim | hil |
// comedi), supervised and logged (app::run_realtime), or the bare latency probe (app::run_probe).
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "hydrosteer/app/run.hpp"

namespace hydrosteer::cli {

namespace {
struct RunOptions {
  app::RunRequest request;
  std::vector<std::string> sets;
  bool probe = false;
  bool mat73 = false;
  int fifo_priority = -1;
  int cpu = -2;
};

void run_command(RunOptions& o) {
  app::RunRequest& r = o.request;
  r.mat_version = o.mat73 ? io::MatVersion::kV73 : io::MatVersion::kV5;
  if (o.fifo_priority >= 0) r.fifo_priority = o.fifo_priority;
  if (o.cpu >= -1) r.cpu = o.cpu;
  r.on_started = [](const std::string& line) { std::cout << line << "\n" << std::flush; };
  r.on_warning = [](const std::string& warning) { std::cerr << warning << "\n"; };
  if (o.probe) {
    const app::ProbeResult probe = call_pipeline([&] {
      r.overrides = parse_overrides(o.sets);
      return app::run_probe(r);
    });
    std::cout << app::probe_text(probe);
    return;
  }
  const app::RunResult result = call_pipeline([&] {
    r.overrides = parse_overrides(o.sets);
    return app::run_realtime(r);
  });
  if (result.outputs_written) std::cout << app::run_text(result);
  if (!result.error.empty()) std::cerr << "error: " << result.error << "\n";
  finish(result.code);
}
}  // namespace

void register_run(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  app::RunRequest& r = o->request;
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run the scenario's controller in the fixed-rate real-time loop against a backend, "
      "supervised and logged; writes DIR/trace.csv, trace.mat, summary.json (as simulate), "
      "rt_stats.json, rt_trace.csv and the raw log rt_log.bin. docs/realtime.md.");
  add_scenario_options(*cmd, r.config, o->sets);  // the file may hold [runtime],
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
  cmd->add_option("--socket", r.socket, "Listen for `hydrosteer ctl` on this Unix-domain socket path");
  cmd->add_option("--panel", r.panel,
                  "Serve the live browser panel on HOST:PORT (127.0.0.1 only unless "
                  "--panel-allow-remote; port 0: any free); prints its URL with the token");
  cmd->add_flag("--panel-allow-remote", r.panel_allow_remote,
                "Let --panel bind an address other than 127.0.0.1 (anyone reaching it with the "
                "token can change gains and stop the loop)");
  cmd->add_option("--panel-wait", r.panel_wait_s,
                  "Wait up to this many s for a browser to open the panel before the loop starts");
  cmd->add_option("--panel-token-file", r.panel_token_file,
                  "Where the panel's token is written, mode 0600 (default OUT/panel.token)");
  cmd->add_option("--fault", r.faults,
                  "Inject a fault: KIND[:key=value,...], e.g. "
                  "sensor_nan:channel=position,start_s=2,duration_s=0.1 (repeatable; kinds and "
                  "keys as in [faults.NAME])");
  cmd->add_option("--fifo-priority", o->fifo_priority,
                  "SCHED_FIFO priority 1..99 of the loop thread (0: SCHED_OTHER)");
  cmd->add_option("--cpu", o->cpu, "Pin the loop thread to this CPU (-1: no affinity)");
  cmd->add_flag("--lock-memory", r.lock_memory, "mlockall the process");
  cmd->add_option("--overrun-policy", r.overrun_policy, "continue, skip or stop_safely");
  cmd->add_flag("--probe", o->probe,
                "Run only the bare clock_nanosleep probe (platform wake-up latency) for "
                "--duration s (default 10) and print its percentiles");
  cmd->add_flag("--mat73", o->mat73, "Write trace.mat as MATLAB 7.3 (HDF5)");
  cmd->footer(app::exit_code_help());
  cmd->callback([o] { run_command(*o); });
}

}  // namespace hydrosteer::cli
