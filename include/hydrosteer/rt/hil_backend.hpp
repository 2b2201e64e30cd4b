#pragma once
/// \file
/// The controller side of the HIL link, a HardwareInterface backend (hardware.hpp): `read`
/// takes the newest authentic measurement from the plant server, `write` seals and sends the
/// command. Lifecycle (hardware.hpp): the constructor validates the options; configure opens
/// the socket; activate sends a hello and waits, bounded, for the plant's first measurement
/// (std::runtime_error with a clear message if none comes); deactivate ends the session.
///
///  - lockstep: write(k) sends command k and waits, up to `lockstep_reply_timeout_s`, for the
///    plant's answer (the measurement of instant k+1, carrying the D/A output it applied), so
///    `applied_voltage()` is the plant's own after each write; read(k) then finds instant k
///    (it too waits, bounded, if the answer is late). A measurement that does not come is
///    replaced by the last one, flagged stale.
///  - free: read(k) never waits: it drains what has arrived and uses the newest instant.
/// Either way a held measurement is at most `max_stale_ticks` ticks old: beyond that read raises
/// kLinkLost (every tick, until fresh data comes), and the supervisor acts. A rejected packet
/// (forged, corrupted, truncated, replayed, reordered, from another session) is never applied;
/// it is counted by reason and raises kPacketRejected on that tick's read.
/// read and write are noexcept, allocate nothing, lock nothing.

#include <cstdint>
#include <optional>
#include <vector>

#include "hydrosteer/rt/faults.hpp"
#include "hydrosteer/rt/hardware.hpp"
#include "hydrosteer/rt/key_file.hpp"
#include "hydrosteer/rt/link_faults.hpp"
#include "hydrosteer/rt/packet.hpp"
#include "hydrosteer/rt/secure_link.hpp"
#include "hydrosteer/rt/tick_record.hpp"
#include "hydrosteer/rt/udp_socket.hpp"

namespace hydrosteer::rt {

struct HilBackendOptions {
  UdpEndpoint plant;                      ///< where plant-server listens
  HilMode mode = HilMode::kFree;
  double control_period_s = 1.0e-3;       ///< must equal the plant scenario's T_c
  std::int64_t period_count = 6000;       ///< K: the run's instants are 0..K
  std::uint32_t max_stale_ticks = 5;      ///< hold the last measurement this long, then kLinkLost
  double connect_timeout_s = 2.0;         ///< for the plant's first measurement
  double lockstep_reply_timeout_s = 1.0;  ///< lockstep: the longest read waits for its instant
  double safe_voltage_V = 0.0;            ///< null: the critically centred valve
  LinkFaultSpec faults;                   ///< applied to the outgoing commands
  /// Command-to-measurement round trips kept (preallocated; the oldest are overwritten).
  std::size_t round_trip_capacity = 1 << 16;
};

class HilBackend {
 public:
  /// Validates the options (throws std::invalid_argument).
  HilBackend(const PreSharedKey& key, const HilBackendOptions& options);
  ~HilBackend();
  /// Opens the socket (throws std::runtime_error).
  void configure();
  /// The hello, and the plant's first measurement within connect_timeout_s (throws
  /// std::runtime_error).
  void activate();
  /// Ends the session (close()).
  void deactivate() noexcept { close(); }
  HilBackend(const HilBackend&) = delete;
  HilBackend& operator=(const HilBackend&) = delete;

  [[nodiscard]] ReadResult read(std::int64_t tick) noexcept;
  [[nodiscard]] WriteResult write(std::int64_t tick, double voltage_V) noexcept;
  [[nodiscard]] double safe_voltage() const noexcept { return options_.safe_voltage_V; }

  /// Ends the session (a goodbye; lockstep: first waits, bounded, for the final packet that
  /// carries the last command's applied voltage). Idempotent; the destructor calls it.
  void close() noexcept;

  /// The newest accepted measurement packet (`tick` -1 before any).
  [[nodiscard]] const MeasurementPayload& last_measurement() const noexcept { return last_; }
  /// The measurement the last read returned (the plant's truth of that instant, for logs).
  [[nodiscard]] const MeasurementPayload& read_measurement() const noexcept { return consumed_; }
  /// Lockstep: the D/A output the plant applied for the last command written (NaN if its
  /// answer did not come); free: NaN (the plant applies it at its own next tick).
  [[nodiscard]] double last_applied_voltage() const noexcept;
  /// The outgoing commands' fault injector, for run-time switching (a [faults] window).
  [[nodiscard]] FaultyTransmitter& command_faults() noexcept { return transmitter_; }

  // --- what the loop's log and fault injector ask of a backend (loop.hpp, faults.hpp) -------
  /// The plant's truth at the instant the last read returned (the HIL plant is simulated).
  [[nodiscard]] PlantTruth truth() const noexcept;
  /// Lockstep: the plant's D/A output for the command just written; free: NaN.
  [[nodiscard]] double applied_voltage() const noexcept { return last_applied_voltage(); }
  /// Cumulative packet counters in the log's layout, with the newest round trip if it is new.
  [[nodiscard]] LinkCounters link_counters() const noexcept;
  /// The packet faults of [faults] (packet_loss, corrupt_packet, replay_packet, delay_spike).
  [[nodiscard]] bool accepts_fault(const FaultKind& kind) const noexcept {
    return is_packet_fault(kind);
  }
  void set_fault(std::size_t index, const FaultKind& kind, bool active) noexcept;
  /// Whether the simulated plant stopped (non-finite or diverged state).
  [[nodiscard]] bool plant_stopped() const noexcept { return plant_stopped_; }
  /// The D/A output the plant applied for command `tick` (lockstep: known once measurement
  /// tick+1 or the final packet arrived); NaN if not known.
  [[nodiscard]] double applied_voltage(std::int64_t tick) const noexcept;
  [[nodiscard]] const PacketCounters& packet_counters() const noexcept { return link_.counters(); }
  [[nodiscard]] const LinkFaultCounters& fault_counters() const noexcept {
    return transmitter_.counters();
  }
  /// Round trips measured so far, ns: command sent -> the measurement echoing it received,
  /// minus the time the command waited in the plant for its tick (the plant reports it).
  [[nodiscard]] std::span<const std::int64_t> round_trips_ns() const noexcept {
    return {round_trips_.data(), round_trip_count_ < round_trips_.size() ? round_trip_count_
                                                                         : round_trips_.size()};
  }
  /// Waits until a measurement newer than the newest held one arrives, or `timeout_s` passes;
  /// true if one came. Not for the loop's tick (it blocks): for benchmarks and diagnostics
  /// that time the link itself (bench/hil_bench.cpp).
  [[nodiscard]] bool await_measurement(double timeout_s) noexcept;
  /// The plant raised kPlantRunComplete (lockstep: the last instant was reached).
  [[nodiscard]] bool plant_run_complete() const noexcept { return plant_complete_; }

 private:
  /// Drains the socket; returns the flags of what it saw (kPacketRejected).
  std::uint32_t drain(std::int64_t now_ns) noexcept;
  void accept(const MeasurementPayload& m, std::int64_t now_ns) noexcept;
  [[nodiscard]] ReadResult result_for(std::int64_t tick, bool fresh,
                                      std::uint32_t flags) noexcept;

  HilBackendOptions options_;
  std::optional<UdpSocket> socket_;  ///< opened by configure
  SecureLink link_;
  FaultyTransmitter transmitter_;
  MeasurementPayload last_{};
  MeasurementPayload consumed_{};
  std::int64_t newest_tick_ = -1;       ///< tick of the newest accepted measurement
  std::int64_t consumed_tick_ = -1;     ///< tick of the measurement the last read returned
  std::uint32_t stale_ticks_ = 0;
  std::uint32_t pending_read_flags_ = kHardwareOk;  ///< seen by write's wait, reported by read
  std::vector<std::int64_t> round_trips_;
  std::size_t round_trip_count_ = 0;
  mutable std::size_t round_trips_logged_ = 0;  ///< link_counters() reports each trip once
  std::int64_t last_echoed_command_time_ns_ = 0;
  /// applied_voltage for the commands of recent ticks (ring indexed by tick).
  std::vector<double> applied_;
  bool plant_complete_ = false;
  bool plant_stopped_ = false;
  bool closed_ = false;
  std::int64_t last_written_tick_ = -1;
};
static_assert(HardwareInterface<HilBackend>);

}  // namespace hydrosteer::rt
