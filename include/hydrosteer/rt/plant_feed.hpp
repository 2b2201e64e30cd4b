#pragma once
/// \file
/// What the plant side publishes for its browser panel (`hydrosteer plant-server --panel`,
/// rt/panel.hpp): the plant's state, the voltage it applies and the link's counters, one
/// relaxed atomic each. The plant server's thread stores them after every pass of its loop
/// (no lock, no allocation); the panel's push thread loads them. Each value is atomic on its
/// own, so a reading taken while the plant steps may mix two adjacent instants; once a session
/// ended they all stand still.

#include <atomic>
#include <cstdint>

namespace hydrosteer::rt {

/// The plant server's session state, as the panel shows it.
enum class PlantSessionState : std::uint8_t { kIdle = 0, kLockstep = 1, kFree = 2, kComplete = 3 };

[[nodiscard]] constexpr const char* plant_session_state_name(PlantSessionState s) noexcept {
  switch (s) {
    case PlantSessionState::kIdle: return "idle";
    case PlantSessionState::kLockstep: return "lockstep";
    case PlantSessionState::kFree: return "free";
    case PlantSessionState::kComplete: return "complete";
  }
  return "unknown";
}

struct PlantFeed {
  // The session.
  std::atomic<std::uint8_t> session_state{0};   ///< PlantSessionState
  std::atomic<std::uint32_t> peer_ipv4{0};      ///< the controller, host byte order (0: none yet)
  std::atomic<std::uint16_t> peer_port{0};
  std::atomic<std::uint64_t> sessions{0};       ///< sessions begun so far
  std::atomic<std::int64_t> tick{0};            ///< the instant the plant stands at
  std::atomic<std::int64_t> period_count{0};    ///< K of the session
  double period_s = 0.0;                        ///< T_c (set before serving, then constant)
  // The plant's true state at `tick` (model::PlantState order) and its inputs.
  std::atomic<double> position_m{0.0};
  std::atomic<double> velocity_m_per_s{0.0};
  std::atomic<double> pressure1_Pa{0.0};
  std::atomic<double> pressure2_Pa{0.0};
  std::atomic<double> applied_voltage_V{0.0};   ///< the D/A output of the command it received
  std::atomic<double> load_force_N{0.0};        ///< the external (load) force at `tick`
  // The link (PacketCounters, LinkFaultCounters, PlantServerStats).
  std::atomic<std::uint64_t> packets_received{0};  ///< authentic packets accepted
  std::atomic<std::uint64_t> packets_sent{0};
  std::atomic<std::uint64_t> packets_rejected{0};
  std::atomic<std::uint64_t> packets_dropped{0};   ///< measurements a --drop-packets fault dropped
  std::atomic<std::uint64_t> commands_applied{0};
  std::atomic<std::uint64_t> commands_late{0};     ///< lockstep: for a tick already passed
  std::atomic<std::uint64_t> periods_without_command{0};
  std::atomic<std::uint64_t> periods_stepped{0};
  std::atomic<std::uint64_t> plant_stops{0};
};

}  // namespace hydrosteer::rt
