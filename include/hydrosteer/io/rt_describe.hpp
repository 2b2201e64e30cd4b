#pragma once
/// \file
/// Parameter tables (Describe<>) of the real-time runtime's configuration: [runtime],
/// [supervisor] and the fault kinds of [faults.NAME]. They drive the TOML loader and its error
/// messages like every other table (docs/realtime.md lists them).

#include <array>
#include <tuple>

#include "hydrosteer/model/parameter_table.hpp"
#include "hydrosteer/rt/faults.hpp"
#include "hydrosteer/rt/loop.hpp"
#include "hydrosteer/rt/supervisor.hpp"

namespace hydrosteer::io {

/// [runtime]: the loop's OS options, overrun policy and log ring.
struct RuntimeSettings {
  int fifo_priority = 0;
  int cpu = -1;
  bool lock_memory = false;
  int prefault_stack_kib = 256;
  rt::OverrunPolicy overrun_policy = rt::OverrunPolicy::kContinue;
  int log_ring_records = 65536;
};

}  // namespace hydrosteer::io

namespace hydrosteer {

template <>
struct Describe<io::RuntimeSettings> {
  using S = io::RuntimeSettings;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(fifo_priority, "1", 0, 99,
                       "SCHED_FIFO priority of the loop thread (1..99); 0 keeps SCHED_OTHER. "
                       "Without the privilege the loop runs without it (one warning, recorded "
                       "in rt_stats.json)."),
      HYDROSTEER_FIELD(cpu, "1", -1, 1023, "Pin the loop thread to this CPU; -1: no affinity."),
      HYDROSTEER_FIELD(prefault_stack_kib, "KiB", 0, 65536,
                       "Stack touched by the loop thread before its first tick (no page fault in "
                       "a tick)."),
      HYDROSTEER_FIELD(log_ring_records, "1", 16, 1 << 24,
                       "Capacity of the log ring in ticks (rounded up to a power of two); the "
                       "writer may fall this far behind before a record is lost."),
      HYDROSTEER_FIELD(overrun_policy, {"continue", "skip", "stop_safely"},
                       "What a tick that ends after the next one was due does: 'continue' (run "
                       "the late ticks back to back), 'skip' (jump to the next future slot), "
                       "'stop_safely' (latch a fault, valve safe, end the run)."),
      HYDROSTEER_FIELD(lock_memory,
                       "mlockall(MCL_CURRENT | MCL_FUTURE): no page of the process is swapped "
                       "out."),
  };
};

template <>
struct Describe<rt::SupervisorSettings> {
  using S = rt::SupervisorSettings;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(envelope_margin_m, "m", {0.0, 1.0},
                       "Position envelope: |x| <= stroke/2 - margin (the measured position). Not "
                        "stated: 0.005, at most a tenth of stroke/2."),
      HYDROSTEER_FIELD(max_velocity_m_per_s, "m/s", kNonNegative,
                       "Largest |velocity| from the position over velocity_window_ticks; 0 "
                       "disables."),
      HYDROSTEER_FIELD(max_chamber_pressure_fraction, "1", kNonNegative,
                       "Largest chamber pressure as a fraction of the supply pressure; 0 "
                       "disables."),
      HYDROSTEER_FIELD(min_pressure_sum_fraction, "1", {0.0, 2.0},
                       "p1 + p2 below this fraction of the supply pressure means the supply is "
                       "lost (a symmetric valve-controlled cylinder keeps p1 + p2 near p_s); 0 "
                       "disables."),
      HYDROSTEER_FIELD(max_position_rate_m_per_s, "m/s", kNonNegative,
                       "A position jump between two fresh samples faster than this is "
                       "implausible; 0 disables."),
      HYDROSTEER_FIELD(max_stall_s, "s", kPositive,
                       "A tick that wakes later than this after its due time is an overrun "
                       "fault."),
      HYDROSTEER_FIELD(safe_ramp_V_per_s, "V/s", kNonNegative,
                       "Ramp from the last command to the safe command at this rate; 0: at once."),
      HYDROSTEER_FIELD(stuck_min_command_V, "V", kNonNegative,
                       "The stuck rule counts an unchanged position reading only while |command| "
                       "is at least this (the valve open: the piston must move)."),
      HYDROSTEER_FIELD(velocity_window_ticks, "1", 1, 1000,
                       "Ticks over which the velocity is differenced (noise / window)."),
      HYDROSTEER_FIELD(stuck_ticks, "1", 0, 1000000,
                       "The position reading unchanged for this many fresh samples while the "
                       "valve is open (stuck_min_command_V) is a stuck sensor; 0 disables."),
      HYDROSTEER_FIELD(max_stale_ticks, "1", 0, 1000000,
                       "Ticks without a fresh sample (sensor dropout, lost packets) before the "
                       "link counts as lost."),
      HYDROSTEER_FIELD(max_bad_samples, "1", 0, 1000000,
                       "Consecutive bad samples (NaN/inf or outside the sensor's range, or a "
                       "controller's dropped-sample fault) ridden through on the held command; "
                       "the next one latches. 0: the first latches."),
      HYDROSTEER_FIELD(rejected_packets_to_latch, "1", 0, 1000000,
                       "Ticks with a rejected packet (forged, corrupted, replayed, reordered), "
                       "since the last clear, that latch a link-integrity fault; 0 disables."),
  };
};

inline constexpr std::array<std::string_view, 3> kSensorChannelNames{"position", "pressure1",
                                                                     "pressure2"};

template <>
struct Describe<rt::SensorDropoutFault> {
  using S = rt::SensorDropoutFault;
  static constexpr std::string_view kind = "sensor_dropout";
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(channel, kSensorChannelNames,
                       "The channel that delivers no fresh sample (its last value is held, "
                       "flagged stale)."),
  };
};

template <>
struct Describe<rt::SensorNanFault> {
  using S = rt::SensorNanFault;
  static constexpr std::string_view kind = "sensor_nan";
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(channel, kSensorChannelNames, "The channel that reads NaN."),
  };
};

template <>
struct Describe<rt::StuckSensorFault> {
  using S = rt::StuckSensorFault;
  static constexpr std::string_view kind = "stuck_sensor";
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(channel, kSensorChannelNames,
                       "The channel that freezes at its value at the fault's start."),
  };
};

template <>
struct Describe<rt::SensorOffsetFault> {
  using S = rt::SensorOffsetFault;
  static constexpr std::string_view kind = "sensor_offset";
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(offset, "channel unit (m or Pa)", {-1.0e8, 1.0e8},
                       "Step added to the channel's reading."),
      HYDROSTEER_FIELD(channel, kSensorChannelNames, "The channel that gets the offset."),
  };
};

template <>
struct Describe<rt::StuckValveFault> {
  using S = rt::StuckValveFault;
  static constexpr std::string_view kind = "stuck_valve";
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(voltage_V, "V", {-100.0, 100.0},
                       "The valve ignores every command and stays at this voltage."),
  };
};

template <>
struct Describe<rt::SupplyLossFault> {
  using S = rt::SupplyLossFault;
  static constexpr std::string_view kind = "supply_loss";
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(remaining_fraction, "1", {0.0, 1.0, true, true},
                       "The supply pressure drops to this fraction of its value (sim backend, HIL "
                       "plant)."),
  };
};

// --- the HIL link's packet faults (applied by the hil backend to its outgoing commands) -------

template <>
struct Describe<rt::PacketLossFault> {
  using S = rt::PacketLossFault;
  static constexpr std::string_view kind = "packet_loss";
  static constexpr auto fields = std::tuple{};
};

template <>
struct Describe<rt::CorruptPacketFault> {
  using S = rt::CorruptPacketFault;
  static constexpr std::string_view kind = "corrupt_packet";
  static constexpr auto fields = std::tuple{};
};

template <>
struct Describe<rt::ReplayPacketFault> {
  using S = rt::ReplayPacketFault;
  static constexpr std::string_view kind = "replay_packet";
  static constexpr auto fields = std::tuple{};
};

template <>
struct Describe<rt::DelaySpikeFault> {
  using S = rt::DelaySpikeFault;
  static constexpr std::string_view kind = "delay_spike";
  static constexpr auto fields = std::tuple{};
};

template <>
struct Describe<rt::FaultSpec> {
  using S = rt::FaultSpec;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_FIELD(start_s, "s", {0.0, 1.0e6}, "Onset of the fault (run time)."),
      HYDROSTEER_FIELD(duration_s, "s", {0.0, 1.0e6},
                       "How long it lasts; 0: until the end of the run."),
  };
};

}  // namespace hydrosteer
