#pragma once
/// \file
/// Records a run, one row per control instant, as columns of doubles (an observer for
/// `Simulator::run`). All storage is allocated at construction for `period_count() + 1` rows,
/// so `on_tick` allocates nothing and throws nothing (real-time safe; tests count allocations).
///
/// Columns: the fixed ones below (SI units in their names), then the controller's internal
/// signals, named "controller_" + C::kSignalNames[i]. Flags and codes are stored as doubles
/// (saturated: 0/1; fault_code: the integer value of control::Fault).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::sim {

/// Names of the fixed columns, in storage order.
inline constexpr std::array<std::string_view, 22> kTraceFixedColumns{
    "time_s",
    "reference_position_m",
    "reference_velocity_m_per_s",
    "reference_acceleration_m_per_s2",
    "reference_jerk_m_per_s3",
    "position_m",
    "velocity_m_per_s",
    "acceleration_m_per_s2",
    "pressure1_Pa",
    "pressure2_Pa",
    "load_pressure_Pa",
    "spool_position_m",
    "spool_velocity_m_per_s",
    "measured_position_m",
    "measured_pressure1_Pa",
    "measured_pressure2_Pa",
    "command_V",
    "applied_voltage_V",
    "saturated",
    "fault_code",
    "external_force_N",
    "external_force_rate_N_per_s",
};

class TraceRecorder {
 public:
  /// Room for `capacity_rows` instants; `signal_names` are the controller's kSignalNames.
  /// Throws std::invalid_argument for a negative capacity or a duplicate column name.
  TraceRecorder(std::int64_t capacity_rows, std::span<const std::string_view> signal_names);

  /// Sized for a simulator's run of controller type C.
  template <class C>
  [[nodiscard]] static TraceRecorder for_run(const Simulator& simulator) {
    return TraceRecorder(simulator.period_count() + 1,
                         std::span<const std::string_view>(C::kSignalNames));
  }

  /// Appends one row. Rows beyond the capacity are dropped and counted (never reallocates);
  /// missing controller signals are stored as NaN.
  void on_tick(const TickRecord& tick, std::span<const double> controller_signals) noexcept;

  /// Forgets the recorded rows (keeps the storage).
  void clear() noexcept;

  [[nodiscard]] std::size_t rows() const noexcept { return rows_; }
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  [[nodiscard]] std::size_t dropped_rows() const noexcept { return dropped_; }
  [[nodiscard]] std::size_t column_count() const noexcept { return names_.size(); }
  [[nodiscard]] const std::vector<std::string>& column_names() const noexcept { return names_; }
  /// The recorded values of column `index` (rows() entries).
  [[nodiscard]] std::span<const double> column(std::size_t index) const noexcept;
  /// The column called `name`; throws std::out_of_range if there is none.
  [[nodiscard]] std::span<const double> column(std::string_view name) const;

 private:
  std::size_t capacity_;
  std::size_t signal_count_;
  std::vector<std::string> names_;
  std::vector<double> storage_;  // column-major: column c occupies [c * capacity_, ...)
  std::size_t rows_ = 0;
  std::size_t dropped_ = 0;
};

}  // namespace hydrosteer::sim
