#pragma once
/// \file
/// The safety supervisor of the real-time loop. Every tick, after the controller, it checks
/// the measurement, the backend's flags and the loop's timing; on the first violation it
/// latches a fault (reason and tick) and from then on replaces the controller's command by the
/// safe command (null for the critically centred valve), at once or along a ramp. The loop and
/// the log keep running; the controller keeps updating (its output is only overridden). The
/// fault is cleared only by an explicit command (`hydrosteer ctl clear-fault`); a condition
/// that persists latches again on the next tick.
///
/// Checks (each configurable, docs/realtime.md "Supervisor rules"):
///   position envelope   |x_meas| <= stroke/2 - envelope_margin_m
///   velocity            |x_k - x_{k-W}| / (W T) <= max_velocity_m_per_s       (0: off)
///   chamber pressure    p1, p2 <= max_chamber_pressure_fraction * p_s            (0: off)
///   supply pressure     p1 + p2 >= min_pressure_sum_fraction * p_s (a symmetric
///                       valve-controlled cylinder keeps p1 + p2 near p_s)         (0: off)
///   bad samples         NaN/inf or outside the sensor's range [min_value, max_value] in any
///                       channel, or a controller that reports a dropped sample: the
///                       controller holds its command and predicts through it, so up to
///                       max_bad_samples consecutive bad samples are counted and ridden
///                       through; the next one latches (0: the first latches)
///   plausibility        the position reading unchanged for stuck_ticks fresh samples while
///                       the valve is open (|command| >= stuck_min_command_V: the piston must
///                       move) (0: off); a jump |x_k - x_{k-1}| / T > max_position_rate_m_per_s
///                       (0: off)
///   link / dropout      no fresh sample for more than max_stale_ticks ticks
///   link integrity      rejected_packets_to_latch ticks, since the last clear, on which the
///                       backend rejected a packet (forged, corrupted, replayed, reordered)
///                       (0: off)
///   overrun             a tick woke more than max_stall_s late, or an overrun with policy
///                       stop-safely
///   backend             device error, plant stopped, write failed
/// `check` is noexcept, allocation-free and O(W).

#include <array>
#include <cstdint>
#include <string_view>

#include "hydrosteer/rt/hardware.hpp"

namespace hydrosteer::rt {

/// Largest share of the half stroke the envelope margin takes when a file states none.
inline constexpr double kDefaultEnvelopeMarginShare = 0.1;

/// The margin of a [supervisor] table that states none: SupervisorSettings{}'s 5 mm, at most
/// kDefaultEnvelopeMarginShare of the half stroke (an 8 mm stroke: 0.4 mm, envelope 3.6 mm).
[[nodiscard]] double default_envelope_margin_m(double stroke_m) noexcept;

/// [supervisor] settings, as configured (Describe<> table in io/rt_describe.hpp).
struct SupervisorSettings {
  /// The position envelope is |x| <= stroke/2 - envelope_margin_m. This default (5 mm) is for
  /// the paper's 160 mm stroke; a configuration that states no margin gets
  /// default_envelope_margin_m(stroke), which is this value capped at a tenth of the half
  /// stroke, so every admissible plant has a non-empty envelope (issue 22 item 21).
  double envelope_margin_m = 0.005;
  double max_velocity_m_per_s = 0.25;
  int velocity_window_ticks = 10;
  double max_chamber_pressure_fraction = 1.5;
  double min_pressure_sum_fraction = 0.5;
  /// A frozen position sensor: its reading bit-identical for this many fresh samples while the
  /// valve is open. On by default: at |u| >= 1 V the paper's piston moves at about 27 mm/s
  /// without load (0.27 m/s at 10 V), 0.54 mm in 20 ms at 1 kHz, about 70 steps of its 16-bit
  /// A/D over 0.5 m, so a reading that does not change is a sensor that does not work
  /// (docs/realtime.md, "Supervisor rules").
  int stuck_ticks = 20;
  /// The command magnitude from which the valve counts as open for the stuck rule (a piston at
  /// rest behind a quantising A/D reads one value, and is commanded about 0 V).
  double stuck_min_command_V = 1.0;
  double max_position_rate_m_per_s = 2.0;
  int max_stale_ticks = 3;
  /// Consecutive bad samples (non-finite or out of the sensor's range, or a controller's
  /// dropped-sample fault) ridden through on the held command before the next one latches.
  /// 3 as max_stale_ticks: 3 ms at 1 kHz is short against the loop's time constants (1/k1 =
  /// 5-10 ms, the observer's 1/omega = 2.5 ms), and a held command of at most 10 V moves the
  /// piston at most 0.27 m/s * 3 ms = 0.8 mm, inside the 5 mm envelope margin
  /// (docs/realtime.md). 0: latch on the first bad sample.
  int max_bad_samples = 3;
  /// A packet that fails authentication or arrives replayed or out of order means the link is
  /// being tampered with or is corrupting data: the backend never applies it (it holds the last
  /// sample), and the supervisor goes safe on the first such tick by default.
  int rejected_packets_to_latch = 1;
  double max_stall_s = 0.02;
  double safe_ramp_V_per_s = 0.0;  ///< 0: the safe command at once
};

/// What the supervisor needs from the plant and sensor description (absolute limits).
struct SupervisorPlant {
  double stroke_m = 0.16;
  double supply_pressure_Pa = 15.0e6;
  std::array<double, 3> channel_min{-0.25, 0.0, 0.0};  ///< position m, pressure1 Pa, pressure2 Pa
  std::array<double, 3> channel_max{0.25, 20.0e6, 20.0e6};
};

/// Why the supervisor latched: bit flags (several can be seen at once). When several fire in
/// the same tick the lowest bit names the fault: causes (a sensor, the link, timing) come before
/// the physical limits they make the plant or the reading cross.
enum FaultReason : std::uint32_t {
  kReasonNone = 0,
  kReasonSensorNonFinite = 1u << 0,
  kReasonSensorOutOfRange = 1u << 1,
  kReasonSensorStuck = 1u << 2,
  kReasonSensorRate = 1u << 3,
  kReasonLinkLoss = 1u << 4,
  kReasonBackend = 1u << 5,
  kReasonOverrun = 1u << 6,
  kReasonController = 1u << 7,  ///< the controller itself reported a fault
  kReasonPositionEnvelope = 1u << 8,
  kReasonVelocity = 1u << 9,
  kReasonChamberPressure = 1u << 10,
  kReasonSupplyPressure = 1u << 11,
  kReasonLinkIntegrity = 1u << 12,  ///< the backend rejected packets (rejected_packets_to_latch)
};
inline constexpr int kFaultReasonCount = 13;

/// snake_case name of one reason bit ("position_envelope", ...); "none" for 0.
[[nodiscard]] std::string_view reason_name(std::uint32_t reason_bit) noexcept;

enum class SupervisorState : std::uint8_t { kRunning = 0, kRamping = 1, kSafe = 2 };
[[nodiscard]] std::string_view state_name(SupervisorState state) noexcept;

/// Everything the supervisor looks at in one tick.
struct SupervisorInput {
  std::int64_t tick = 0;
  const ReadResult* read = nullptr;
  std::uint32_t write_flags = 0;  ///< flags of the previous write
  std::uint8_t controller_fault = 0;
  double command_V = 0.0;
  std::int64_t lateness_ns = 0;  ///< wake-up minus due time
};

class Supervisor {
 public:
  /// Throws std::invalid_argument for a period <= 0 or a window beyond kMaxWindow.
  Supervisor(const SupervisorSettings& settings, const SupervisorPlant& plant, double period_s,
             double safe_voltage_V);

  static constexpr int kMaxWindow = 1000;

  /// The command to write this tick (the controller's, or the safe / ramped one).
  [[nodiscard]] double check(const SupervisorInput& input) noexcept;

  /// Latches `reason` now (used by the loop for overruns under policy stop-safely).
  void latch(std::int64_t tick, std::uint32_t reason) noexcept;
  /// Clears a latched fault (the explicit command); the checks start afresh.
  void clear() noexcept;

  [[nodiscard]] bool faulted() const noexcept { return state_ != SupervisorState::kRunning; }
  [[nodiscard]] SupervisorState state() const noexcept { return state_; }
  /// The first reason of the latched fault and its tick (-1: none since the last clear).
  [[nodiscard]] std::uint32_t first_reason() const noexcept { return first_reason_; }
  [[nodiscard]] std::int64_t fault_tick() const noexcept { return fault_tick_; }
  /// Every reason seen since the last clear.
  [[nodiscard]] std::uint32_t reasons() const noexcept { return reasons_; }
  [[nodiscard]] double safe_voltage() const noexcept { return safe_V_; }
  /// Bad samples seen since construction or the last clear, and how many in a row now.
  [[nodiscard]] std::int64_t bad_samples() const noexcept { return bad_samples_; }
  /// Ticks with a stale sample (no fresh measurement), since construction or the last clear.
  [[nodiscard]] std::int64_t stale_samples() const noexcept { return stale_samples_; }
  [[nodiscard]] int consecutive_bad_samples() const noexcept { return consecutive_bad_; }

 private:
  [[nodiscard]] std::uint32_t violations(const SupervisorInput& input) noexcept;

  SupervisorSettings settings_;
  SupervisorPlant plant_;
  double period_s_;
  double safe_V_;
  double envelope_m_;
  // latched state
  SupervisorState state_ = SupervisorState::kRunning;
  std::uint32_t first_reason_ = kReasonNone;
  std::uint32_t reasons_ = kReasonNone;
  std::int64_t fault_tick_ = -1;
  double output_V_ = 0.0;  ///< the last command handed out (the ramp starts here)
  // plausibility history (fresh samples only)
  std::array<double, 3> last_value_{};
  std::array<int, 3> unchanged_{};
  bool primed_ = false;
  std::array<double, kMaxWindow + 1> position_history_{};
  int history_count_ = 0;
  int history_head_ = 0;
  int rejected_ticks_ = 0;  ///< ticks with kPacketRejected since the last clear
  std::int64_t bad_samples_ = 0;
  std::int64_t stale_samples_ = 0;
  int consecutive_bad_ = 0;
};

}  // namespace hydrosteer::rt
