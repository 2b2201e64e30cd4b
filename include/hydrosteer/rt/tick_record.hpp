#pragma once
/// \file
/// The per-tick log record of the real-time loop: one fixed-layout, trivially copyable struct
/// per tick, pushed by the loop into the log ring (spsc_ring.hpp) and streamed to disk by the
/// writer thread (log_writer.hpp). Kept in its own header so backends can fill their own
/// counters (the HIL link's packet counters live in `LinkCounters`).
///
/// Times are nanoseconds on CLOCK_MONOTONIC relative to the loop's start t0, so tick k is due
/// at due_ns = k * T. Doubles are SI like everywhere else.

#include <array>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "hydrosteer/control/types.hpp"

namespace hydrosteer::rt {

/// Most controller signals a record carries (the largest controller has fewer).
inline constexpr std::size_t kMaxLoggedSignals = 16;

/// What only a simulated plant knows (the sim backend and the HIL plant server fill it; a DAQ
/// backend leaves `available` false and the trace shows NaN).
struct PlantTruth {
  bool available = false;
  double position_m = std::numeric_limits<double>::quiet_NaN();
  double velocity_m_per_s = std::numeric_limits<double>::quiet_NaN();
  double acceleration_m_per_s2 = std::numeric_limits<double>::quiet_NaN();
  double pressure1_Pa = std::numeric_limits<double>::quiet_NaN();
  double pressure2_Pa = std::numeric_limits<double>::quiet_NaN();
  double spool_position_m = std::numeric_limits<double>::quiet_NaN();
  double spool_velocity_m_per_s = std::numeric_limits<double>::quiet_NaN();
  double external_force_N = std::numeric_limits<double>::quiet_NaN();
  double external_force_rate_N_per_s = std::numeric_limits<double>::quiet_NaN();
};

/// Packet counters of a networked backend, cumulative since the start (zero for sim/comedi).
struct LinkCounters {
  std::uint64_t sent = 0;
  std::uint64_t received = 0;
  std::uint64_t rejected_authentication = 0;
  std::uint64_t rejected_replay = 0;
  std::uint64_t rejected_reorder = 0;
  std::uint64_t rejected_malformed = 0;
  std::uint64_t lost = 0;        ///< never arrived (gaps in the peer's sequence numbers)
  std::uint64_t late = 0;        ///< arrived after the tick they belong to was read
  std::uint64_t stale_reads = 0; ///< ticks read without their instant's measurement
  std::int64_t round_trip_ns = -1;  ///< command-to-measurement round trip this tick, -1: none
};

/// What a plant has reported applying, as a networked backend knows it at a tick: the D/A
/// outputs for the commands of ticks first_tick .. first_tick + kTicks - 1 (NaN: not known). A
/// free-running HIL plant applies a command after the tick that wrote it and reports it with a
/// later measurement; read_log puts each report on its tick.
struct AppliedReport {
  static constexpr std::size_t kTicks = 8;
  std::int64_t first_tick = -1;  ///< -1: nothing reported
  std::array<double, kTicks> voltage_V{};
};

/// One tick of the loop.
struct LogRecord {
  std::int64_t tick = 0;
  std::int64_t due_ns = 0;    ///< scheduled wake-up, k * T after t0
  std::int64_t wake_ns = 0;   ///< when the loop actually woke
  std::int64_t end_ns = 0;    ///< after the write (wake_ns..end_ns is the TET)
  std::int64_t controller_ns = 0;  ///< controller update + supervisor only
  control::Measurement measurement;  ///< as the controller saw it (after fault injection)
  control::ReferenceSample reference;
  double command_V = 0.0;            ///< the controller's output
  double written_V = 0.0;            ///< what the supervisor let through to write()
  double applied_V = std::numeric_limits<double>::quiet_NaN();  ///< after the D/A (sim: exact)
  AppliedReport reported_applied;  ///< a plant's report of an earlier tick's D/A output
  PlantTruth truth;
  LinkCounters link;
  std::uint32_t read_flags = 0;      ///< HardwareFlag bits of read()
  std::uint32_t write_flags = 0;     ///< HardwareFlag bits of write()
  std::uint32_t stale_ticks = 0;
  std::uint32_t active_faults = 0;   ///< bit i: injected fault i of the [faults] table active
  std::uint32_t supervisor_reasons = 0;  ///< FaultReason bits latched so far
  std::uint8_t supervisor_state = 0;     ///< SupervisorState
  std::uint8_t controller_fault = 0;     ///< control::Fault
  std::uint8_t saturated = 0;
  std::uint8_t signal_count = 0;
  std::array<double, kMaxLoggedSignals> signals{};
};
static_assert(std::is_trivially_copyable_v<LogRecord>, "records are copied as bytes");

/// Things that happen rarely, logged with their tick (fault latch and clear, gain changes,
/// stop requests). `code` and `detail` depend on the kind.
enum class EventKind : std::uint8_t {
  kFaultLatched = 1,   ///< code: FaultReason bit of the first reason
  kFaultCleared = 2,
  kGainsApplied = 3,   ///< code: sequence number of the ctl request
  kGainsRefused = 4,   ///< code: sequence number (the running controller refused them)
  kFaultInjected = 5,  ///< code: index in the [faults] table
  kFaultInjectionEnded = 6,
  kStopRequested = 7,  ///< code: 1 duration reached, 2 signal, 3 ctl stop, 4 overrun policy
  kOverrun = 8,        ///< detail: ticks skipped (policy skip) or 0
  kLoopStarted = 9,    ///< detail: t0, the absolute CLOCK_MONOTONIC time of tick 0 (ns)
  kAppliedVoltage = 10,  ///< tick: a command's tick; detail: the bits of its D/A output (double)
};

struct LogEvent {
  std::int64_t tick = 0;
  EventKind kind = EventKind::kFaultLatched;
  std::uint32_t code = 0;
  std::int64_t detail = 0;
};
static_assert(std::is_trivially_copyable_v<LogEvent>);

}  // namespace hydrosteer::rt
