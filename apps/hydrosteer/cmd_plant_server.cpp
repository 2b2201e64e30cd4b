// `hydrosteer plant-server`: the simulated plant of a scenario behind the authenticated UDP
// link, for `hydrosteer run --backend hil` (app::serve_plant).
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "hydrosteer/app/plant_server.hpp"
#include "stop_signals.hpp"

namespace hydrosteer::cli {

namespace {

struct PlantServerOptions {
  app::PlantServerRequest request;
  std::vector<std::int64_t> drop_packets;  // START COUNT
  std::vector<double> delay_spike;         // TICK SECONDS
};

}  // namespace

void register_plant_server(CLI::App& app) {
  auto o = std::make_shared<PlantServerOptions>();
  app::PlantServerRequest& r = o->request;
  CLI::App* cmd = app.add_subcommand(
      "plant-server",
      "Serve the simulated plant of a scenario over the authenticated UDP link to `hydrosteer "
      "run --backend hil` (lockstep or free-running, as the controller asks). Stops on SIGINT / "
      "SIGTERM or after --max-sessions sessions.");
  cmd->add_option("--config", r.config,
                  "Scenario TOML file or built-in name (the plant, sensors, D/A, reference, "
                  "disturbance and T_c)")
      ->required();
  cmd->add_option("--listen", r.listen, "IPv4 address:port to listen on (port 0: any)")
      ->capture_default_str();
  cmd->add_option("--key", r.key, "Pre-shared key file (hydrosteer keygen), mode 0600")->required();
  cmd->add_option("--port-file", r.port_file,
                  "Write the bound port to this file once listening (for scripts)");
  cmd->add_option("--max-sessions", r.max_sessions,
                  "Exit after this many controller sessions (0: serve until stopped)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--idle-timeout", r.idle_timeout_s,
                  "End a session after this many seconds without a command")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--panel", r.panel,
                  "Serve the plant side's browser panel on HOST:PORT (the plant's state and the "
                  "link; no actions; 127.0.0.1 only unless --panel-allow-remote; port 0: any "
                  "free); prints its URL with the token");
  cmd->add_flag("--panel-allow-remote", r.panel_allow_remote,
                "Let --panel bind an address other than 127.0.0.1");
  cmd->add_option("--panel-token-file", r.panel_token_file,
                  "Where the panel's token is written, mode 0600 (default plant_panel.token)");
  cmd->add_option("--drop-packets", o->drop_packets,
                  "Fault: drop the measurements of COUNT ticks from tick START")
      ->expected(2)
      ->type_name("START COUNT");
  cmd->add_option("--corrupt-packet", r.faults.corrupt_tick,
                  "Fault: flip a ciphertext bit of the measurement of this tick");
  cmd->add_option("--replay-packet", r.faults.replay_tick,
                  "Fault: send the measurement of the previous tick again at this tick");
  cmd->add_option("--delay-spike", o->delay_spike,
                  "Fault: hold the measurements from tick TICK back for SECONDS")
      ->expected(2)
      ->type_name("TICK SECONDS");
  cmd->footer(app::exit_code_help());
  cmd->callback([o] {
    app::PlantServerRequest& request = o->request;
    if (o->drop_packets.size() == 2) {
      request.faults.loss_start_tick = o->drop_packets[0];
      request.faults.loss_ticks = o->drop_packets[1];
    }
    if (o->delay_spike.size() == 2) {
      request.faults.delay_tick = static_cast<std::int64_t>(o->delay_spike[0]);
      request.faults.delay_s = o->delay_spike[1];
    }
    const StopOnSignals signals;
    request.stop = &stop_requested();
    request.on_listening = [](const std::string& scenario, double period_s, std::int64_t periods,
                              const std::string& endpoint) {
      std::cout << fmt::format("plant-server  scenario {}, T_c = {:g} s, {} periods\n"
                               "listening     {} (lockstep or free, as the controller asks)\n",
                               scenario, period_s, periods, endpoint)
                << std::flush;
    };
    request.on_panel_listening = [](const std::string& line) {
      std::cout << line << "\n" << std::flush;
    };
    const app::PlantServerResult result = call_pipeline([&] { return app::serve_plant(request); });
    const rt::PlantServerStats& s = result.stats;
    std::cout << fmt::format(
        "stopped       {} sessions, {} periods stepped, {} commands applied, {} late, "
        "{} periods held without a command, {} plant stops\n"
        "link          {}\n",
        s.sessions, s.periods_stepped, s.commands_applied, s.commands_late,
        s.periods_without_command, s.plant_stops, app::packet_counters_text(result.packets));
  });
}

}  // namespace hydrosteer::cli
