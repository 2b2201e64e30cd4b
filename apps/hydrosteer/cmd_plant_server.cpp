// `hydrosteer plant-server`: the simulated plant of a scenario behind the authenticated UDP link,
// for `hydrosteer run --backend hil`.
#include <csignal>
#include <fstream>
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/rt/plant_server.hpp"

namespace hydrosteer::cli {

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");
extern "C" void request_stop(int) { g_stop.store(true); }

struct PlantServerCliOptions {
  std::string config;
  std::string listen = "127.0.0.1:47000";
  std::string key;
  std::string port_file;
  int max_sessions = 0;
  double idle_timeout_s = 1.0;
  std::vector<std::int64_t> drop_packets;  // START COUNT
  std::int64_t corrupt_packet = -1;
  std::int64_t replay_packet = -1;
  std::vector<double> delay_spike;  // TICK SECONDS
};

std::string counters_text(const rt::PacketCounters& c) {
  std::string text = fmt::format("sent {}, accepted {}, rejected {}", c.sent, c.accepted,
                                 c.rejected_total());
  for (std::size_t i = 0; i < rt::kRejectReasonCount; ++i) {
    if (c.rejected[i] != 0) {
      text += fmt::format(" ({} {})", rt::to_string(static_cast<rt::RejectReason>(i)),
                          c.rejected[i]);
    }
  }
  return text;
}

}  // namespace

void register_plant_server(CLI::App& app) {
  auto options = std::make_shared<PlantServerCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plant-server",
      "Serve the simulated plant of a scenario over the authenticated UDP link to `hydrosteer "
      "run --backend hil` (lockstep or free-running, as the controller asks). Stops on SIGINT / "
      "SIGTERM or after --max-sessions sessions.");
  cmd->add_option("--config", options->config,
                  "Scenario TOML file or built-in name (the plant, sensors, D/A, reference, "
                  "disturbance and T_c)")
      ->required();
  cmd->add_option("--listen", options->listen, "IPv4 address:port to listen on (port 0: any)")
      ->capture_default_str();
  cmd->add_option("--key", options->key, "Pre-shared key file (hydrosteer keygen), mode 0600")
      ->required();
  cmd->add_option("--port-file", options->port_file,
                  "Write the bound port to this file once listening (for scripts)");
  cmd->add_option("--max-sessions", options->max_sessions,
                  "Exit after this many controller sessions (0: serve until stopped)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--idle-timeout", options->idle_timeout_s,
                  "End a session after this many seconds without a command")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--drop-packets", options->drop_packets,
                  "Fault: drop the measurements of COUNT ticks from tick START")
      ->expected(2)
      ->type_name("START COUNT");
  cmd->add_option("--corrupt-packet", options->corrupt_packet,
                  "Fault: flip a ciphertext bit of the measurement of this tick");
  cmd->add_option("--replay-packet", options->replay_packet,
                  "Fault: send the measurement of the previous tick again at this tick");
  cmd->add_option("--delay-spike", options->delay_spike,
                  "Fault: hold the measurements from tick TICK back for SECONDS")
      ->expected(2)
      ->type_name("TICK SECONDS");
  cmd->footer(kExitCodeHelp);
  cmd->callback([options] {
    const auto fail = [](const std::string& message) {
      std::cerr << "error: " << message << "\n";
      finish(kExitInvalidInput);
    };
    try {
      sim::LoadedInputs inputs;
      const sim::Scenario scenario = io::resolve_scenario(options->config, &inputs);
      const rt::PreSharedKey key = rt::read_key_file(options->key);
      rt::PlantServerOptions server_options;
      server_options.listen = rt::parse_endpoint(options->listen);
      server_options.max_sessions = options->max_sessions;
      server_options.session_idle_timeout_s = options->idle_timeout_s;
      if (options->drop_packets.size() == 2) {
        server_options.faults.loss_start_tick = options->drop_packets[0];
        server_options.faults.loss_ticks = options->drop_packets[1];
      }
      server_options.faults.corrupt_tick = options->corrupt_packet;
      server_options.faults.replay_tick = options->replay_packet;
      if (options->delay_spike.size() == 2) {
        server_options.faults.delay_tick = static_cast<std::int64_t>(options->delay_spike[0]);
        server_options.faults.delay_s = options->delay_spike[1];
      }
      sim::Simulator simulator = rt::make_plant_simulator(scenario, inputs);
      rt::PlantServer server(simulator, key, server_options);
      const rt::UdpEndpoint bound = server.local_endpoint();
      std::cout << fmt::format(
                       "plant-server  scenario {}, T_c = {:g} s, {} periods\n"
                       "listening     {} (lockstep or free, as the controller asks)\n",
                       scenario.name, scenario.simulation.control_period_s,
                       simulator.period_count(), bound.describe())
                << std::flush;
      if (!options->port_file.empty()) {
        // Written to a temporary and renamed, so a script never reads half a number.
        const std::string temporary = options->port_file + ".tmp";
        std::ofstream(temporary) << bound.port() << "\n";
        std::filesystem::rename(temporary, options->port_file);
      }
      std::signal(SIGINT, request_stop);
      std::signal(SIGTERM, request_stop);
      server.serve(g_stop);
      const rt::PlantServerStats& s = server.stats();
      std::cout << fmt::format(
          "stopped       {} sessions, {} periods stepped, {} commands applied, {} late, "
          "{} periods held without a command, {} plant stops\n"
          "link          {}\n",
          s.sessions, s.periods_stepped, s.commands_applied, s.commands_late,
          s.periods_without_command, s.plant_stops, counters_text(server.packet_counters()));
    } catch (const io::InputError& e) {
      fail(e.what());
    } catch (const rt::KeyFileError& e) {
      fail(e.what());
    } catch (const std::invalid_argument& e) {
      fail(e.what());
    } catch (const std::runtime_error& e) {
      fail(e.what());
    }
  });
}

}  // namespace hydrosteer::cli
