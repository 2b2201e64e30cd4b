#pragma once
/// \file
/// What flows between the plant side and a controller in one control period.
///
/// The controller contract (ros2_control's split of configure and update):
///  - construction (or `configure`) validates gains and may allocate;
///  - `reset()` returns to the initial internal state, noexcept;
///  - `update(measurement, reference) -> Command` runs once per control period, is noexcept,
///    allocates nothing, has bounded time, and never returns a non-finite voltage;
///  - a bad sample (a non-finite or out-of-range measurement or reference: `screen()`) is a
///    dropped sample: the controller holds its last command (0 V before the first good one),
///    its estimators predict through the period (time update without the measurement
///    correction, so they do not skip a period), adaptation and integrators are frozen, the
///    fault names the cause (kNonFiniteMeasurement / kOutOfRangeMeasurement) and
///    `dropped_samples()` counts it. Whether a run of dropped samples is tolerated is the
///    caller's decision (the real-time supervisor: SupervisorSettings::max_bad_samples);
///  - a non-finite result of the law itself (kNonFiniteComputation) resets the controller and
///    commands 0 V: its state is no longer trustworthy, so holding would hold garbage;
///  - internal signals are readable after each update for traces (`signals()`); after a
///    dropped sample they are those of the last good update.
/// `ControllerLike` in controller.hpp checks this at compile time.

#include <cstdint>
#include <limits>

namespace hydrosteer::control {

/// Samples that reach the controller at one control instant. Units: SI.
struct Measurement {
  double time_s = 0.0;
  double position_m = 0.0;    ///< piston position from the position sensor
  double pressure1_Pa = 0.0;  ///< chamber 1 gauge pressure from its sensor
  double pressure2_Pa = 0.0;  ///< chamber 2 gauge pressure from its sensor
  /// Truth, available only in simulation for "ideal state" studies; NaN on the rig.
  double true_velocity_m_per_s = std::numeric_limits<double>::quiet_NaN();
  double true_acceleration_m_per_s2 = std::numeric_limits<double>::quiet_NaN();
};

/// Desired trajectory and its analytic time derivatives at one instant.
struct ReferenceSample {
  double position_m = 0.0;
  double velocity_m_per_s = 0.0;
  double acceleration_m_per_s2 = 0.0;
  double jerk_m_per_s3 = 0.0;
};

/// Why a controller refused to act on a sample. The two measurement faults are dropped samples
/// (the last command is held); kNonFiniteComputation nulls the output.
enum class Fault : std::uint8_t {
  kNone = 0,
  kNonFiniteMeasurement,   ///< NaN or inf in a measurement or the reference
  kOutOfRangeMeasurement,  ///< a measurement outside its sensor's physical range
  kNonFiniteComputation,   ///< the control law produced a non-finite value (output nulled)
};

/// A dropped sample: the measurement (or reference) could not be used, the command was held.
[[nodiscard]] constexpr bool is_dropped_sample(Fault fault) noexcept {
  return fault == Fault::kNonFiniteMeasurement || fault == Fault::kOutOfRangeMeasurement;
}


/// The controller's output for one period.
struct Command {
  double voltage_V = 0.0;  ///< valve command, already limited to the output range
  Fault fault = Fault::kNone;
  bool saturated = false;  ///< the unconstrained law asked for more than the output range
};

/// The held command of a dropped sample: the last command's voltage and saturation flag.
[[nodiscard]] constexpr Command held_command(const Command& last, Fault fault) noexcept {
  return Command{last.voltage_V, fault, last.saturated};
}

/// Physical range a plausible measurement lies in; outside it the controller faults.
struct MeasurementRange {
  double max_abs_position_m = 1.0;
  double min_pressure_Pa = -0.2e6;
  double max_pressure_Pa = 60.0e6;
};

[[nodiscard]] constexpr bool is_finite(double x) noexcept {
  return x - x == 0.0;  // false for NaN and +-inf, and constexpr (std::isfinite is not in C++20)
}

/// Checks a measurement and reference; returns the fault to raise, if any.
[[nodiscard]] constexpr Fault screen(const Measurement& m, const ReferenceSample& r,
                                     const MeasurementRange& range) noexcept {
  if (!is_finite(m.position_m) || !is_finite(m.pressure1_Pa) || !is_finite(m.pressure2_Pa) ||
      !is_finite(r.position_m) || !is_finite(r.velocity_m_per_s) ||
      !is_finite(r.acceleration_m_per_s2) || !is_finite(r.jerk_m_per_s3)) {
    return Fault::kNonFiniteMeasurement;
  }
  const auto outside = [&](double p) { return p < range.min_pressure_Pa || p > range.max_pressure_Pa; };
  if (m.position_m > range.max_abs_position_m || m.position_m < -range.max_abs_position_m ||
      outside(m.pressure1_Pa) || outside(m.pressure2_Pa)) {
    return Fault::kOutOfRangeMeasurement;
  }
  return Fault::kNone;
}

[[nodiscard]] const char* to_string(Fault fault) noexcept;

}  // namespace hydrosteer::control
