#include "hydrosteer/app/plant_server.hpp"

#include <fstream>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/rt/key_file.hpp"
#include "hydrosteer/rt/panel.hpp"

namespace hydrosteer::app {

std::string packet_counters_text(const rt::PacketCounters& c) {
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

PlantServerResult serve_plant(const PlantServerRequest& request) {
  sim::LoadedInputs inputs;
  const sim::Scenario scenario = io::resolve_scenario(request.config, &inputs);
  const rt::PreSharedKey key = rt::read_key_file(request.key);
  rt::PlantServerOptions options;
  options.max_sessions = request.max_sessions;
  options.session_idle_timeout_s = request.idle_timeout_s;
  options.faults = request.faults;
  try {
    options.listen = rt::parse_endpoint(request.listen);
    sim::Simulator simulator = rt::make_plant_simulator(scenario, inputs);
    rt::PlantServer server(simulator, key, options);
    const rt::UdpEndpoint bound = server.local_endpoint();
    if (request.on_listening) {
      request.on_listening(scenario.name, scenario.simulation.control_period_s,
                           simulator.period_count(), bound.describe());
    }
    if (!request.port_file.empty()) {
      // Written to a temporary and renamed, so a script never reads half a number.
      const std::filesystem::path temporary = request.port_file.string() + ".tmp";
      std::ofstream(temporary) << bound.port() << "\n";
      std::filesystem::rename(temporary, request.port_file);
    }
    // The panel is declared after the server, so it stops before the feed it reads goes.
    std::optional<rt::PanelServer> panel;
    if (!request.panel.empty()) {
      rt::PanelOptions panel_options;
      try {
        panel_options.address = rt::parse_panel_address(request.panel, request.panel_allow_remote);
      } catch (const std::invalid_argument& e) {
        throw io::InputError({"--panel"}, "", e.what());
      }
      panel_options.token_file =
          request.panel_token_file.empty() ? "plant_panel.token" : request.panel_token_file;
      panel_options.description = {{"side", "plant"},
                                   {"scenario", scenario.name},
                                   {"period_s", scenario.simulation.control_period_s},
                                   {"periods", simulator.period_count()},
                                   {"listen", bound.describe()},
                                   {"max_control_voltage_V", scenario.plant.valve.max_control_voltage_V}};
      panel_options.on_listening = request.on_panel_listening;
      panel.emplace(std::move(panel_options));
      panel->start(server.feed());
    }
    const std::atomic<bool> never{false};
    server.serve(request.stop != nullptr ? *request.stop : never);
    return {server.stats(), server.packet_counters()};
  } catch (const io::InputError&) {
    throw;
  } catch (const std::filesystem::filesystem_error& e) {
    throw io::OutputError(e.what());
  } catch (const std::invalid_argument& e) {
    throw io::InputError({}, "", e.what());
  } catch (const std::runtime_error& e) {  // the socket: in use, not permitted
    throw io::InputError({}, "", e.what());
  }
}

}  // namespace hydrosteer::app
