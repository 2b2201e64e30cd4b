#pragma once
/// \file
/// The HIL plant side: the simulated plant behind the authenticated UDP link, driven by a
/// sim::Stepper as `Simulator::run` drives its own (sample / actuate / advance), so a lockstep
/// session reproduces `simulate` bit for bit (doubles travel bit-exact).
///
/// A session begins with the handshake of secure_link.hpp: an authentic hello (mode, control
/// period, number of periods; the period must equal the scenario's, otherwise the hello is
/// refused and counted under hello_refused, never as accepted), the plant's challenge, the
/// controller's confirm. It ends with a goodbye, the last instant, a plant stop, or
/// `session_idle_timeout_s` without a command. One session at a time: a hello while a session
/// is live is refused (hello_refused), and no captured packet can open a session.
///
///  - lockstep: the plant answers the confirm with the measurement of instant 0. A command for
///    tick k (the plant waiting at instant j <= k) holds the last applied voltage over the
///    periods j..k-1 whose commands were lost (as a valve holds its input), applies the command's
///    D/A output over [t_k, t_k+1] and answers with the measurement of instant k+1. A command
///    for the last instant K is answered with a final packet (tick K+1, kPlantRunComplete)
///    carrying its applied voltage. Commands for ticks already passed are ignored (counted).
///  - free: the plant keeps its own clock, aligned with the controller's ticks: it answers the
///    confirm with the measurement of instant 0 and waits; each command tells when its tick was
///    due on the controller (its arrival minus k T_c minus the send lateness it carries), and
///    the earliest such estimate is the plant's tick 0, t0 (a later, more delayed packet never
///    moves it). Instant j >= 1 is then stepped at t0 + j T_c - T_c / 2 on an absolute
///    schedule: half a period before the controller's tick j, so its measurement is there when
///    the controller reads (both ends agree on tick 0, and time_s matches the reference). The
///    plant applies the newest command received before each instant and sends the measurement
///    of every instant whether or not a command came (kPlantCommandMissed). A command for the
///    last instant K is answered with the final packet, as in lockstep.

#include <array>
#include <atomic>
#include <cstdint>

#include "hydrosteer/model/plant_state.hpp"
#include "hydrosteer/rt/key_file.hpp"
#include "hydrosteer/rt/link_faults.hpp"
#include "hydrosteer/rt/plant_feed.hpp"
#include "hydrosteer/rt/secure_link.hpp"
#include "hydrosteer/rt/udp_socket.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/scenario.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::rt {

/// The simulated plant of a validated scenario, built as `simulate` builds it (the scenario's
/// reference and disturbance, the CSV samples the loader read in `inputs`), so a lockstep
/// session reproduces `simulate`. Throws std::invalid_argument for CSV samples not loaded, and
/// for integrator = "cvode" (not real-time, and not linked into the rt layer).
[[nodiscard]] sim::Simulator make_plant_simulator(const sim::Scenario& scenario,
                                                  const sim::LoadedInputs& inputs = {});

struct PlantServerOptions {
  UdpEndpoint listen;                  ///< e.g. 127.0.0.1:0 (any free port)
  double session_idle_timeout_s = 1.0; ///< a session without a command for this long ends
  int max_sessions = 0;                ///< serve() returns after this many sessions; 0: never
  LinkFaultSpec faults;                ///< applied to the plant's outgoing measurements
};

/// Challenges the plant keeps waiting for their confirm, and how long each stays valid.
inline constexpr std::size_t kPendingChallenges = 16;
inline constexpr double kChallengeLifetime_s = 1.0;

struct PlantServerStats {
  std::uint64_t sessions = 0;
  std::uint64_t hellos_refused = 0;      ///< wrong period, or another session is live
  std::uint64_t challenges_sent = 0;     ///< hellos answered with a challenge
  std::uint64_t confirms_refused = 0;    ///< confirms for no pending challenge (replays, late)
  std::uint64_t periods_stepped = 0;
  std::uint64_t commands_applied = 0;
  std::uint64_t commands_late = 0;       ///< lockstep: for a tick already passed
  std::uint64_t periods_without_command = 0;  ///< held the last voltage (lost / late commands)
  std::uint64_t plant_stops = 0;         ///< the plant's state went non-finite or diverged
};

class PlantServer {
 public:
  /// Binds the socket (throws std::runtime_error if it cannot) and validates the options
  /// (std::invalid_argument). `simulator` is stepped in place and must outlive the server (it is
  /// not moved: a CVODE simulator holds references into itself).
  PlantServer(sim::Simulator& simulator, const PreSharedKey& key, const PlantServerOptions& options);

  [[nodiscard]] UdpEndpoint local_endpoint() const { return socket_.local_endpoint(); }

  /// Serves sessions until `stop` becomes true or max_sessions sessions have ended. Checks
  /// `stop` at least every 50 ms.
  void serve(const std::atomic<bool>& stop);

  [[nodiscard]] const PlantServerStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const PacketCounters& packet_counters() const noexcept { return link_.counters(); }
  [[nodiscard]] const LinkFaultCounters& fault_counters() const noexcept {
    return transmitter_.counters();
  }
  /// The plant's state and the link's counters for the plant side's panel (plant_feed.hpp),
  /// stored by serve()'s thread after every pass of its loop; safe to read from any thread.
  [[nodiscard]] const PlantFeed& feed() const noexcept { return feed_; }

 private:
  enum class Phase { kIdle, kLockstep, kFree, kComplete };

  void handle_datagram(std::span<const std::uint8_t> datagram, const UdpEndpoint& from,
                       std::int64_t now_ns);
  void on_hello(const OpenedPacket& hello, const HelloPayload& payload, const UdpEndpoint& from,
                std::int64_t now_ns);
  void on_confirm(const OpenedPacket& confirm, const ConfirmPayload& payload,
                  const UdpEndpoint& from, std::int64_t now_ns);
  void end_session() noexcept;
  void on_command(const CommandPayload& command, std::int64_t now_ns) noexcept;
  /// Steps period [t_j, t_j+1] with `voltage_V`; false (and the session ends) if the plant stops.
  bool step_period(double voltage_V) noexcept;
  void send_measurement(std::int64_t tick, std::uint32_t flags, std::int64_t now_ns) noexcept;
  void free_tick(std::int64_t now_ns) noexcept;
  /// Stores the session, the plant's state and the counters into feed_ (relaxed atomics).
  void publish_feed() noexcept;
  /// Free mode: when instant tick_ + 1 is due (INT64_MAX before the first command aligned t0).
  [[nodiscard]] std::int64_t next_free_due_ns() const noexcept;

  /// A challenge sent, waiting for its confirm.
  struct PendingChallenge {
    bool used = true;  ///< free slot
    std::uint64_t controller_session = 0;
    std::uint64_t plant_session = 0;
    HandshakeNonce controller_nonce{};
    HandshakeNonce plant_nonce{};
    HelloPayload hello{};
    std::int64_t expires_ns = 0;
  };
  std::array<PendingChallenge, kPendingChallenges> pending_{};
  std::size_t next_pending_ = 0;  ///< the slot the next challenge takes (oldest first)

  sim::Simulator& simulator_;
  UdpSocket socket_;
  SecureLink link_;
  PlantServerOptions options_;
  FaultyTransmitter transmitter_;
  PlantServerStats stats_;
  std::int64_t control_period_ns_;

  // The session.
  Phase phase_ = Phase::kIdle;
  UdpEndpoint peer_;
  std::int64_t period_count_ = 0;  ///< K of this session
  std::int64_t tick_ = 0;          ///< j: the instant the plant stands at
  sim::Stepper stepper_;  ///< the plant at instant tick_ (the one way to drive the simulator)
  sim::Simulator::Sample sample_{};
  double held_voltage_V_ = 0.0;
  /// The voltages of the last steps, newest first (NaN before the run): what a measurement
  /// reports of the periods before its own (MeasurementPayload::earlier_applied_V).
  std::array<double, 4> step_history_V_{};
  std::int64_t last_command_time_ns_ = 0;     ///< controller's send time of the applied command
  std::int64_t last_command_arrival_ns_ = 0;  ///< when it arrived here
  std::int64_t last_activity_ns_ = 0;
  std::int64_t free_t0_ns_ = 0;      ///< free: the controller's tick 0, as this clock sees it
  bool free_aligned_ = false;        ///< free: t0 known (a command arrived)
  bool stopped_ = false;             ///< the plant stopped (non-finite or diverged state)
  bool fresh_command_ = false;                ///< free: a command arrived since the last tick
  double pending_voltage_V_ = 0.0;            ///< free: the newest command's D/A output
  std::int64_t pending_tick_ = -1;
  PlantFeed feed_;
};

}  // namespace hydrosteer::rt
