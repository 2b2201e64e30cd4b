#pragma once
/// \file
/// The controller side of the HIL link, a HardwareInterface backend (hardware.hpp): `read`
/// takes the authentic measurement of its instant from the plant server, `write` seals and
/// sends the command. Lifecycle: the constructor validates the options; configure opens the
/// socket; activate runs the handshake (secure_link.hpp: hello, challenge, confirm) and waits,
/// bounded by connect_timeout_s, for the plant's measurement of instant 0 (std::runtime_error
/// with a clear message if none comes); deactivate ends the session.
///
/// Per-tick deadline. The loop tells the backend its schedule (on_schedule: tick k is due at
/// t0 + k T). Every wait of tick k ends by
///     deadline(k) = max(due(k) + reply_window, start of read(k) + reply_window / 2)
/// with reply_window = reply_window_periods T (default half a period): a lost or late packet
/// costs one stale tick, never more than the window, and a dead plant cannot hold the loop
/// (its waits end on time, and an ICMP error never makes them spin: udp_socket.hpp). Without a
/// schedule (a caller that drives the backend itself) due(k) is the read's start.
///
///  - lockstep: write(k) sends command k and waits, until the tick's deadline, for the plant's
///    answer (the measurement of instant k+1, carrying the D/A output it applied), so
///    `applied_voltage()` is the plant's own after each write; read(k) finds instant k (it too
///    waits, until the deadline, if the answer is late).
///  - free: read(k) takes the measurement of instant k (the plant steps each instant half a
///    period before the controller's tick; plant_server.hpp), waiting for it until the tick's
///    deadline if the plant is late. Each command carries its send lateness, from which the plant aligns
///    its instants with the controller's ticks (both ends agree on tick 0).
/// Either way the measurement of instant k is fresh at tick k; without it the tick is stale:
/// the newest older measurement is held, flagged kMeasurementStale with stale_ticks counting
/// the stale ticks in a row, and beyond max_stale_ticks read raises kLinkLost (every tick,
/// until a fresh one). A controller that falls behind (a host stall) and catches up finds each
/// instant's measurement already queued: those ticks are fresh, not stale, so a stall is never
/// taken for lost packets. Lost packets are counted from the sequence numbers' gaps, late ones
/// (arrived after their tick was read) apart. A rejected packet (forged, corrupted, truncated,
/// replayed, reordered, from another session) is never applied; it is counted by reason and
/// raises kPacketRejected on that tick's read. read and write are noexcept, allocate nothing,
/// lock nothing.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "hydrosteer/rt/faults.hpp"
#include "hydrosteer/rt/hardware.hpp"
#include "hydrosteer/rt/key_file.hpp"
#include "hydrosteer/rt/link_faults.hpp"
#include "hydrosteer/rt/packet.hpp"
#include "hydrosteer/rt/secure_link.hpp"
#include "hydrosteer/rt/supervisor.hpp"
#include "hydrosteer/rt/tick_record.hpp"
#include "hydrosteer/rt/udp_socket.hpp"

namespace hydrosteer::rt {

struct HilBackendOptions {
  UdpEndpoint plant;                      ///< where plant-server listens
  HilMode mode = HilMode::kFree;
  double control_period_s = 1.0e-3;       ///< must equal the plant scenario's T_c
  std::int64_t period_count = 6000;       ///< K: the run's instants are 0..K
  /// Hold the last measurement this many stale ticks in a row, then kLinkLost: the
  /// supervisor's own count (one rule, one default).
  std::uint32_t max_stale_ticks = static_cast<std::uint32_t>(SupervisorSettings{}.max_stale_ticks);
  double connect_timeout_s = 2.0;         ///< the handshake, up to the measurement of instant 0
  /// The reply window, in control periods: how long after its due time a tick waits for the
  /// plant (file comment). 0.5: a tick never runs into the next one. Longer windows (e.g.
  /// 1000 for a bit-for-bit lockstep run on a loaded host) trade the schedule for determinism.
  double reply_window_periods = 0.5;
  double safe_voltage_V = 0.0;            ///< null: the critically centred valve
  LinkFaultSpec faults;                   ///< applied to the outgoing commands
  /// Command-to-measurement round trips kept (preallocated; the oldest are overwritten).
  std::size_t round_trip_capacity = 1 << 16;
};

/// How long close() waits for the plant's final packet: the reply window, at least this.
inline constexpr double kHilCloseWait_s = 0.05;

class HilBackend {
 public:
  /// Validates the options (throws std::invalid_argument).
  HilBackend(const PreSharedKey& key, const HilBackendOptions& options);
  ~HilBackend();
  HilBackend(const HilBackend&) = delete;
  HilBackend& operator=(const HilBackend&) = delete;

  /// Opens the socket (throws std::runtime_error).
  void configure();
  /// The handshake, and the plant's measurement of instant 0 within connect_timeout_s (throws
  /// std::runtime_error naming what did not answer).
  void activate();
  /// Ends the session (close()).
  void deactivate() noexcept { close(); }
  /// The loop's schedule: tick k due at t0_ns + k period_ns (CLOCK_MONOTONIC).
  void on_schedule(std::int64_t t0_ns, std::int64_t period_ns) noexcept;

  [[nodiscard]] ReadResult read(std::int64_t tick) noexcept;
  [[nodiscard]] WriteResult write(std::int64_t tick, double voltage_V) noexcept;
  [[nodiscard]] double safe_voltage() const noexcept { return options_.safe_voltage_V; }

  /// Ends the session (a goodbye; first waits, bounded by max(reply window, kHilCloseWait_s),
  /// for the final packet that carries the last command's applied voltage). Idempotent; the
  /// destructor calls it.
  void close() noexcept;

  /// The newest accepted measurement packet (`tick` -1 before any).
  [[nodiscard]] const MeasurementPayload& last_measurement() const noexcept { return newest_; }
  /// The measurement the last read returned (the plant's truth of that instant, for logs).
  [[nodiscard]] const MeasurementPayload& read_measurement() const noexcept { return consumed_; }
  /// The outgoing commands' fault injector, for run-time switching (a [faults] window).
  [[nodiscard]] FaultyTransmitter& command_faults() noexcept { return transmitter_; }

  // --- what the loop's log and fault injector ask of a backend (loop.hpp, faults.hpp) -------
  /// The plant's truth at the instant the last read returned (the HIL plant is simulated).
  [[nodiscard]] PlantTruth truth() const noexcept;
  /// The plant's D/A output for the command just written (lockstep: known once its answer
  /// came; free: the plant applies it later, so NaN here: the log takes it from the
  /// measurement that reports it, reported_applied()).
  [[nodiscard]] double applied_voltage() const noexcept;
  /// The D/A outputs the plant has reported for the commands of the last AppliedReport::kTicks
  /// ticks up to the one read last (NaN where none came yet).
  [[nodiscard]] AppliedReport reported_applied() const noexcept;
  /// Cumulative packet counters in the log's layout, with the newest round trip if it is new.
  [[nodiscard]] LinkCounters link_counters() const noexcept;
  /// The packet faults of [faults] (packet_loss, corrupt_packet, replay_packet, delay_spike).
  [[nodiscard]] bool accepts_fault(const FaultKind& kind) const noexcept {
    return is_packet_fault(kind);
  }
  void set_fault(std::size_t index, const FaultKind& kind, bool active) noexcept;
  /// Whether the simulated plant stopped (non-finite or diverged state).
  [[nodiscard]] bool plant_stopped() const noexcept { return plant_stopped_; }
  /// The D/A output the plant applied for command `tick` (known once a measurement reporting
  /// it, or the final packet, arrived); NaN if not known.
  [[nodiscard]] double applied_voltage(std::int64_t tick) const noexcept;
  [[nodiscard]] const PacketCounters& packet_counters() const noexcept { return link_.counters(); }
  [[nodiscard]] const LinkFaultCounters& fault_counters() const noexcept {
    return transmitter_.counters();
  }
  /// Ticks read without their instant's measurement, and of those the measurements that came
  /// after their tick was read (late); the rest never came (lost: link_counters().lost).
  [[nodiscard]] std::uint64_t stale_reads() const noexcept { return stale_reads_; }
  [[nodiscard]] std::uint64_t late_measurements() const noexcept { return late_; }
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
  /// Ticks whose D/A output the plant reported only after they left the window the log records
  /// carry (reported_applied): the session logs them at the end (kAppliedVoltage events).
  [[nodiscard]] std::span<const std::int64_t> late_applied_reports() const noexcept {
    return {late_reports_.data(), late_report_count_};
  }
  /// The plant raised kPlantRunComplete (the last instant was reached).
  [[nodiscard]] bool plant_run_complete() const noexcept { return plant_complete_; }

 private:
  /// Drains the socket; returns the flags of what it saw (kPacketRejected).
  std::uint32_t drain(std::int64_t now_ns) noexcept;
  void accept(const MeasurementPayload& m, std::int64_t now_ns) noexcept;
  /// Records the plant's report of the D/A output for `tick` (`overwrite`: the newest report
  /// of a period wins; otherwise only an unknown one is filled).
  void learn_applied(std::int64_t tick, double voltage_V, bool overwrite) noexcept;
  [[nodiscard]] bool have(std::int64_t tick) const noexcept;
  /// Waits, until `deadline_ns`, for the measurement of `tick`; returns what the drains saw.
  std::uint32_t wait_for(std::int64_t tick, std::int64_t deadline_ns) noexcept;
  [[nodiscard]] std::int64_t deadline_for(std::int64_t tick, std::int64_t now_ns) const noexcept;
  void handshake(std::int64_t deadline_ns);

  HilBackendOptions options_;
  std::optional<UdpSocket> socket_;  ///< opened by configure
  SecureLink link_;
  FaultyTransmitter transmitter_;
  std::int64_t period_ns_;
  std::int64_t reply_window_ns_;
  // The schedule the loop announced (on_schedule).
  bool has_schedule_ = false;
  std::int64_t t0_ns_ = 0;
  // The handshake.
  std::uint64_t session_ = 0;
  HandshakeNonce nonce_{};
  // Measurements: a ring indexed by tick (a catching-up controller finds each instant there).
  std::vector<MeasurementPayload> ring_;
  MeasurementPayload newest_{};
  MeasurementPayload consumed_{};
  std::int64_t newest_tick_ = -1;    ///< tick of the newest accepted measurement
  std::int64_t consumed_tick_ = -1;  ///< tick of the measurement the last read returned
  std::int64_t read_tick_ = -1;      ///< the tick of the last read
  std::uint32_t stale_ticks_ = 0;
  std::uint64_t stale_reads_ = 0;
  std::uint64_t late_ = 0;
  std::uint32_t pending_read_flags_ = kHardwareOk;  ///< seen by write's wait, reported by read
  std::int64_t tick_deadline_ns_ = 0;               ///< deadline of the tick being run
  std::vector<std::int64_t> round_trips_;
  std::size_t round_trip_count_ = 0;
  mutable std::size_t round_trips_logged_ = 0;  ///< link_counters() reports each trip once
  std::int64_t last_echoed_command_time_ns_ = 0;
  /// applied_voltage for the commands of recent ticks (ring indexed by tick).
  std::vector<double> applied_;
  std::vector<std::int64_t> late_reports_;
  std::size_t late_report_count_ = 0;
  std::uint64_t late_reports_dropped_ = 0;
  bool plant_complete_ = false;
  bool plant_stopped_ = false;
  bool active_ = false;
  bool closed_ = false;
  std::int64_t last_written_tick_ = -1;
};
static_assert(HardwareInterface<HilBackend>);

}  // namespace hydrosteer::rt
