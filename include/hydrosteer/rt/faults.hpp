#pragma once
/// \file
/// Fault injection: what the [faults] table (or `--fault` on the command line) describes, and
/// the decorator that applies the sensor and valve faults to any backend.
///
/// Each entry of [faults] is a named sub-table with `kind`, `start_s` and `duration_s`
/// (0: until the end), plus the kind's own keys (docs/realtime.md "Fault injection"):
///
///   [faults.position_nan]
///   kind = "sensor_nan"
///   channel = "position"
///   start_s = 2.0
///   duration_s = 0.1
///
/// Kinds applied here (on the controller's side of the hardware interface, so they work with
/// every backend): sensor_dropout, sensor_nan, stuck_sensor, sensor_offset, stuck_valve.
/// Kinds a backend applies itself (the plant or the link): supply_loss (the sim backend; the
/// HIL plant server), and the packet attacks of the HIL link (packet_loss, corrupt_packet,
/// replay_packet, delay_spike: the hil backend applies them to its outgoing commands; added by that
/// backend). A backend that cannot apply a kind refuses it at configure time.

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "hydrosteer/rt/hardware.hpp"
#include "hydrosteer/rt/tick_record.hpp"

namespace hydrosteer::rt {

enum class SensorChannel : std::uint8_t { kPosition = 0, kPressure1 = 1, kPressure2 = 2 };

/// No fresh sample from the channel: the last value is held and flagged stale.
struct SensorDropoutFault {
  SensorChannel channel = SensorChannel::kPosition;
};
/// The channel reads NaN.
struct SensorNanFault {
  SensorChannel channel = SensorChannel::kPosition;
};
/// The channel freezes at the value it had when the fault began.
struct StuckSensorFault {
  SensorChannel channel = SensorChannel::kPosition;
};
/// The channel reads `offset` (its unit: m or Pa) too high.
struct SensorOffsetFault {
  SensorChannel channel = SensorChannel::kPosition;
  double offset = 0.005;
};
/// The valve ignores commands and stays at `voltage_V`.
struct StuckValveFault {
  double voltage_V = 3.0;
};
/// The supply pressure drops to `remaining_fraction` of its value (a backend fault).
struct SupplyLossFault {
  double remaining_fraction = 0.05;
};

/// Packet faults of the HIL link, applied by the hil backend to its outgoing commands over
/// the fault's window (link_faults.hpp): every command dropped (a burst of packet loss).
struct PacketLossFault {};
/// One command, the first of the window, with a ciphertext bit flipped.
struct CorruptPacketFault {};
/// The command before the window's first sent again after it (a replay).
struct ReplayPacketFault {};
/// Every command of the window held back, then delivered in order when the window ends.
struct DelaySpikeFault {};

/// Every kind; backends add theirs here (keep the order: it is the [faults] kind list).
using FaultKind = std::variant<SensorDropoutFault, SensorNanFault, StuckSensorFault,
                               SensorOffsetFault, StuckValveFault, SupplyLossFault,
                               PacketLossFault, CorruptPacketFault, ReplayPacketFault,
                               DelaySpikeFault>;

struct FaultSpec {
  std::string name;        ///< the sub-table's name, e.g. "position_nan"
  FaultKind kind;
  double start_s = 0.0;    ///< onset (run time)
  double duration_s = 0.0; ///< 0: until the end of the run
};

/// `kind` spelling of an alternative ("sensor_nan", ...): the [faults] kind names.
[[nodiscard]] inline std::string_view fault_kind_name(const FaultKind& kind) noexcept {
  constexpr std::array<std::string_view, std::variant_size_v<FaultKind>> kNames{
      "sensor_dropout", "sensor_nan", "stuck_sensor", "sensor_offset", "stuck_valve",
      "supply_loss", "packet_loss", "corrupt_packet", "replay_packet", "delay_spike"};
  return kNames[kind.index()];
}

/// The HIL link's packet faults (the hil backend applies them).
[[nodiscard]] inline bool is_packet_fault(const FaultKind& kind) noexcept {
  return std::holds_alternative<PacketLossFault>(kind) ||
         std::holds_alternative<CorruptPacketFault>(kind) ||
         std::holds_alternative<ReplayPacketFault>(kind) ||
         std::holds_alternative<DelaySpikeFault>(kind);
}

/// Faults applied on the controller's side of any backend (true) or by the backend (false).
[[nodiscard]] inline bool applied_by_injector(const FaultKind& kind) noexcept {
  return !std::holds_alternative<SupplyLossFault>(kind) && !is_packet_fault(kind);
}

/// At most this many entries in [faults] (bits of LogRecord::active_faults).
inline constexpr std::size_t kMaxFaults = 32;

/// A fault's tick window [first, end) on the loop's schedule.
struct FaultWindow {
  std::int64_t first_tick = 0;
  std::int64_t end_tick = std::numeric_limits<std::int64_t>::max();
};

/// The schedule of a [faults] table at a control period. Throws std::invalid_argument for more
/// than kMaxFaults entries.
[[nodiscard]] std::vector<FaultWindow> fault_windows(const std::vector<FaultSpec>& faults,
                                                     double period_s);

/// A backend that applies faults itself provides
///   bool accepts_fault(const FaultKind&) const;        (configure time)
///   void set_fault(std::size_t index, const FaultKind&, bool active) noexcept;
template <class H>
concept FaultAwareBackend = requires(H& h, const H& ch, const FaultKind& kind, std::size_t i) {
  { ch.accepts_fault(kind) } -> std::convertible_to<bool>;
  { h.set_fault(i, kind, true) } noexcept;
};

/// Wraps a backend and applies the [faults] schedule. It is itself a HardwareInterface, so the
/// loop does not know it is there. read/write stay noexcept and allocation-free.
template <HardwareInterface H>
class FaultInjector {
 public:
  /// Holds the schedule (throws std::invalid_argument for more than kMaxFaults entries).
  FaultInjector(H& hardware, std::vector<FaultSpec> faults, double period_s)
      : hardware_(hardware), faults_(std::move(faults)), windows_(fault_windows(faults_, period_s)) {
    for (const FaultWindow& w : windows_) {
      lengths_.push_back(w.end_tick == kUntilTheEnd ? kUntilTheEnd : w.end_tick - w.first_tick);
    }
  }

  /// On-demand injection (`ctl trigger-fault`, the panel): a new value of `trigger`
  /// ((serial << 8) | index) restarts fault `index`'s window at the tick that reads it, for its
  /// duration_s. A [faults] entry whose start_s lies beyond the run is thus injected only on
  /// demand. Requests arriving within one tick coalesce into the last. Set before activate().
  void watch_triggers(const std::atomic<std::uint64_t>& trigger) noexcept {
    trigger_ = &trigger;
    trigger_seen_ = trigger.load(std::memory_order_relaxed);
  }

  /// Configures the backend, then refuses (std::invalid_argument) a fault that needs the
  /// backend when the backend cannot apply it.
  void configure() {
    hardware_.configure();
    for (const auto& f : faults_) {
      if (applied_by_injector(f.kind)) continue;
      bool accepted = false;
      if constexpr (FaultAwareBackend<H>) accepted = hardware_.accepts_fault(f.kind);
      if (!accepted) {
        throw std::invalid_argument("faults." + f.name + ": kind '" +
                                    std::string(fault_kind_name(f.kind)) +
                                    "' cannot be injected with this backend");
      }
    }
  }
  void activate() {
    hardware_.activate();
    active_ = 0;
  }
  void deactivate() noexcept { hardware_.deactivate(); }

  [[nodiscard]] ReadResult read(std::int64_t tick) noexcept {
    update_active(tick);
    ReadResult r = hardware_.read(tick);
    if (active_ == 0) {
      held_ = r.measurement;
      return r;
    }
    for (std::size_t i = 0; i < faults_.size(); ++i) {
      if (!(active_ & (1u << i))) continue;
      std::visit([&](const auto& f) noexcept { apply(f, i, r); }, faults_[i].kind);
    }
    held_ = r.measurement;
    return r;
  }

  [[nodiscard]] WriteResult write(std::int64_t tick, double voltage_V) noexcept {
    for (std::size_t i = 0; i < faults_.size(); ++i) {
      if (!(active_ & (1u << i))) continue;
      if (const auto* stuck = std::get_if<StuckValveFault>(&faults_[i].kind)) {
        voltage_V = stuck->voltage_V;
      }
    }
    return hardware_.write(tick, voltage_V);
  }

  [[nodiscard]] double safe_voltage() const noexcept { return hardware_.safe_voltage(); }

  // What the backend reports beyond the concept, passed through for the log record.
  [[nodiscard]] PlantTruth truth() const noexcept
    requires requires(const H& h) { { h.truth() } -> std::convertible_to<PlantTruth>; }
  {
    return hardware_.truth();
  }
  [[nodiscard]] double applied_voltage() const noexcept
    requires requires(const H& h) { { h.applied_voltage() } -> std::convertible_to<double>; }
  {
    return hardware_.applied_voltage();
  }
  [[nodiscard]] LinkCounters link_counters() const noexcept
    requires requires(const H& h) { { h.link_counters() } -> std::convertible_to<LinkCounters>; }
  {
    return hardware_.link_counters();
  }
  [[nodiscard]] AppliedReport reported_applied() const noexcept
    requires requires(const H& h) { { h.reported_applied() } -> std::convertible_to<AppliedReport>; }
  {
    return hardware_.reported_applied();
  }
  void on_schedule(std::int64_t t0_ns, std::int64_t period_ns) noexcept
    requires requires(H& h) { h.on_schedule(t0_ns, period_ns); }
  {
    hardware_.on_schedule(t0_ns, period_ns);
  }

  /// Bit i: fault i active this tick.
  [[nodiscard]] std::uint32_t active_faults() const noexcept { return active_; }
  [[nodiscard]] H& backend() noexcept { return hardware_; }
  [[nodiscard]] const std::vector<FaultSpec>& faults() const noexcept { return faults_; }

 private:
  static double& channel_of(control::Measurement& m, SensorChannel c) noexcept {
    switch (c) {
      case SensorChannel::kPosition: return m.position_m;
      case SensorChannel::kPressure1: return m.pressure1_Pa;
      case SensorChannel::kPressure2: return m.pressure2_Pa;
    }
    return m.position_m;
  }

  void take_trigger(std::int64_t tick) noexcept {
    if (trigger_ == nullptr) return;
    const std::uint64_t request = trigger_->load(std::memory_order_relaxed);
    if (request == trigger_seen_) return;
    trigger_seen_ = request;
    const std::size_t index = static_cast<std::size_t>(request & 0xffu);
    if (index >= windows_.size()) return;
    windows_[index].first_tick = tick;
    windows_[index].end_tick = lengths_[index] == kUntilTheEnd ? kUntilTheEnd : tick + lengths_[index];
  }

  void update_active(std::int64_t tick) noexcept {
    take_trigger(tick);
    std::uint32_t now = 0;
    for (std::size_t i = 0; i < windows_.size(); ++i) {
      if (tick >= windows_[i].first_tick && tick < windows_[i].end_tick) now |= 1u << i;
    }
    const std::uint32_t started = now & ~active_;
    const std::uint32_t ended = active_ & ~now;
    for (std::size_t i = 0; i < faults_.size(); ++i) {
      const std::uint32_t bit = 1u << i;
      if (started & bit) {
        onset_[i] = held_;
        onset_stale_[i] = 0;
        if (!applied_by_injector(faults_[i].kind)) {
          if constexpr (FaultAwareBackend<H>) hardware_.set_fault(i, faults_[i].kind, true);
        }
      }
      if ((ended & bit) && !applied_by_injector(faults_[i].kind)) {
        if constexpr (FaultAwareBackend<H>) hardware_.set_fault(i, faults_[i].kind, false);
      }
    }
    active_ = now;
  }

  void apply(const SensorDropoutFault& f, std::size_t i, ReadResult& r) noexcept {
    channel_of(r.measurement, f.channel) = channel_of(held_, f.channel);
    r.flags |= kMeasurementStale;
    r.stale_ticks = std::max(r.stale_ticks, ++onset_stale_[i]);
  }
  void apply(const SensorNanFault& f, std::size_t, ReadResult& r) noexcept {
    channel_of(r.measurement, f.channel) = std::numeric_limits<double>::quiet_NaN();
  }
  void apply(const StuckSensorFault& f, std::size_t i, ReadResult& r) noexcept {
    channel_of(r.measurement, f.channel) = channel_of(onset_[i], f.channel);
  }
  void apply(const SensorOffsetFault& f, std::size_t, ReadResult& r) noexcept {
    channel_of(r.measurement, f.channel) += f.offset;
  }
  template <class Other>
  void apply(const Other&, std::size_t, ReadResult&) noexcept {}  // valve and backend faults

  H& hardware_;
  std::vector<FaultSpec> faults_;
  std::vector<FaultWindow> windows_;
  static constexpr std::int64_t kUntilTheEnd = std::numeric_limits<std::int64_t>::max();
  std::vector<std::int64_t> lengths_;  ///< each window's length in ticks (or kUntilTheEnd)
  const std::atomic<std::uint64_t>* trigger_ = nullptr;
  std::uint64_t trigger_seen_ = 0;
  std::uint32_t active_ = 0;
  control::Measurement held_{};
  std::array<control::Measurement, kMaxFaults> onset_{};
  std::array<std::uint32_t, kMaxFaults> onset_stale_{};
};

}  // namespace hydrosteer::rt
