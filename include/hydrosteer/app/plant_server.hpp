#pragma once
/// \file
/// The `hydrosteer plant-server` pipeline: the simulated plant of a scenario (the simulator
/// sim::Assembly builds, rt::make_plant_simulator) behind the authenticated UDP link, for
/// `run --backend hil` (lockstep or free-running, as the controller asks), with the packet
/// faults a test asks for. Serves until `stop` is set or `max_sessions` sessions ended.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "hydrosteer/rt/link_faults.hpp"
#include "hydrosteer/rt/plant_server.hpp"

namespace hydrosteer::app {

struct PlantServerRequest {
  std::string config;  ///< scenario file or built-in name (plant, sensors, D/A, reference, T_c)
  std::string listen = "127.0.0.1:47000";  ///< IPv4 address:port (port 0: any free port)
  std::filesystem::path key;                ///< pre-shared key file (hydrosteer keygen), 0600
  /// Written (atomically: a temporary renamed) with the bound port once listening; empty: none.
  std::filesystem::path port_file;
  int max_sessions = 0;          ///< 0: serve until stopped
  double idle_timeout_s = 1.0;   ///< end a session after this long without a command
  rt::LinkFaultSpec faults;      ///< packet faults (drop, corrupt, replay, delay)
  const std::atomic<bool>* stop = nullptr;  ///< set (e.g. by SIGINT) to stop serving
  // the plant side's browser panel (rt/panel.hpp; docs/realtime.md "The plant side's panel")
  std::string panel;               ///< HOST:PORT to serve it on (port 0: any free); empty: none
  bool panel_allow_remote = false; ///< allow a HOST other than 127.0.0.1
  /// Where the panel's token goes (mode 0600, removed when serving ends); empty:
  /// plant_panel.token in the current directory.
  std::filesystem::path panel_token_file;
  /// Called once the panel listens, with its "panel      http://...?token=..." line.
  std::function<void(const std::string&)> on_panel_listening = {};
  /// Called once listening: the scenario, its period and period count, the bound endpoint.
  std::function<void(const std::string& scenario, double period_s, std::int64_t periods,
                     const std::string& endpoint)>
      on_listening = {};
};

struct PlantServerResult {
  rt::PlantServerStats stats;
  rt::PacketCounters packets;
};

/// Throws io::InputError for invalid input (scenario, key file, endpoint, a simulator the
/// scenario cannot make) and io::OutputError when the port file cannot be written.
[[nodiscard]] PlantServerResult serve_plant(const PlantServerRequest& request);

/// "sent N, accepted N, rejected N (reason N) ...": the link's packet counters.
[[nodiscard]] std::string packet_counters_text(const rt::PacketCounters& counters);

}  // namespace hydrosteer::app
