#include "hydrosteer/sim/trace.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace hydrosteer::sim {

TraceRecorder::TraceRecorder(std::int64_t capacity_rows,
                             std::span<const std::string_view> signal_names)
    : capacity_(0), signal_count_(signal_names.size()) {
  if (capacity_rows < 0) throw std::invalid_argument("trace capacity must be >= 0 rows");
  capacity_ = static_cast<std::size_t>(capacity_rows);
  names_.reserve(kTraceFixedColumns.size() + signal_count_);
  for (const auto name : kTraceFixedColumns) names_.emplace_back(name);
  for (const auto name : signal_names) {
    std::string column = "controller_" + std::string(name);
    if (std::find(names_.begin(), names_.end(), column) != names_.end()) {
      throw std::invalid_argument("duplicate trace column '" + column + "'");
    }
    names_.push_back(std::move(column));
  }
  // names x capacity must not wrap around (a wrapped size allocated a small buffer that the
  // run then wrote far past: issue 9's SIGSEGV). run_budget refuses such runs earlier.
  if (capacity_ > storage_.max_size() / names_.size()) {
    throw std::invalid_argument(fmt::format(
        "a trace of {} rows x {} columns exceeds the addressable memory", capacity_, names_.size()));
  }
  storage_.assign(names_.size() * capacity_, std::numeric_limits<double>::quiet_NaN());
}

void TraceRecorder::on_tick(const TickRecord& tick,
                            std::span<const double> controller_signals) noexcept {
  if (rows_ >= capacity_) {
    ++dropped_;
    return;
  }
  const auto& x = tick.state;
  const std::array<double, kTraceFixedColumns.size()> fixed{
      tick.time_s,
      tick.reference.position_m,
      tick.reference.velocity_m_per_s,
      tick.reference.acceleration_m_per_s2,
      tick.reference.jerk_m_per_s3,
      x.position(),
      x.velocity(),
      tick.acceleration_m_per_s2,
      x.pressure1(),
      x.pressure2(),
      x.load_pressure(),
      x.spool_position(),
      x.spool_velocity(),
      tick.measurement.position_m,
      tick.measurement.pressure1_Pa,
      tick.measurement.pressure2_Pa,
      tick.command.voltage_V,
      tick.applied_voltage_V,
      tick.command.saturated ? 1.0 : 0.0,
      static_cast<double>(static_cast<int>(tick.command.fault)),
      tick.disturbance.force_N,
      tick.disturbance.rate_N_per_s,
  };
  std::size_t c = 0;
  for (const double value : fixed) storage_[c++ * capacity_ + rows_] = value;
  for (std::size_t i = 0; i < signal_count_; ++i, ++c) {
    storage_[c * capacity_ + rows_] = i < controller_signals.size()
                                          ? controller_signals[i]
                                          : std::numeric_limits<double>::quiet_NaN();
  }
  ++rows_;
}

void TraceRecorder::clear() noexcept {
  rows_ = 0;
  dropped_ = 0;
}

std::span<const double> TraceRecorder::column(std::size_t index) const noexcept {
  if (index >= names_.size()) return {};
  return {storage_.data() + index * capacity_, rows_};
}

std::span<const double> TraceRecorder::column(std::string_view name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  if (it == names_.end()) throw std::out_of_range("no trace column '" + std::string(name) + "'");
  return column(static_cast<std::size_t>(it - names_.begin()));
}

}  // namespace hydrosteer::sim
