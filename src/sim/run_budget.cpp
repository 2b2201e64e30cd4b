#include "hydrosteer/sim/run_budget.hpp"

#include <utility>

#include <cmath>

#include <fmt/format.h>

#include "hydrosteer/sim/trace.hpp"

namespace hydrosteer::sim {

std::string describe_bytes(double bytes) {
  constexpr double kKiB = 1024.0;
  if (bytes >= kKiB * kKiB * kKiB * kKiB) return fmt::format("{:.3g} TiB", bytes / (kKiB * kKiB * kKiB * kKiB));
  if (bytes >= kKiB * kKiB * kKiB) return fmt::format("{:.3g} GiB", bytes / (kKiB * kKiB * kKiB));
  if (bytes >= kKiB * kKiB) return fmt::format("{:.3g} MiB", bytes / (kKiB * kKiB));
  if (bytes >= kKiB) return fmt::format("{:.3g} KiB", bytes / kKiB);
  return fmt::format("{:.0f} bytes", bytes);
}

std::optional<FieldError> period_count_error(double duration_s, double control_period_s) {
  const double periods = duration_s / control_period_s;
  if (periods <= kMaxPeriodCount) return std::nullopt;
  return FieldError{"simulation.control_period_s", control_period_s,
                    fmt::format("duration_s / control_period_s = {:.4g} periods, more than "
                                "2^53 = {:.4g}: raise control_period_s or shorten duration_s",
                                periods, kMaxPeriodCount)};
}

RunBudget run_budget(const SimulationSettings& settings, std::size_t controller_signals,
                     double max_trace_bytes) {
  RunBudget b;
  b.max_trace_bytes = max_trace_bytes;
  b.trace_columns = kTraceFixedColumns.size() + controller_signals;
  const double duration = settings.duration_s;
  const double period = settings.control_period_s;
  if (!(duration > 0.0) || !std::isfinite(duration) || !(period > 0.0) || !std::isfinite(period)) {
    b.errors.push_back({"simulation.duration_s", duration,
                        "duration_s and control_period_s must be finite and > 0 s"});
    return b;
  }
  b.periods = std::round(duration / period);
  if (auto error = period_count_error(duration, period)) {
    b.errors.push_back(std::move(*error));
    return b;
  }
  const double columns = static_cast<double>(b.trace_columns);
  constexpr double kBytesPerDouble = sizeof(double);
  b.trace_rows = b.periods + 1.0;
  b.trace_bytes = b.trace_rows * columns * kBytesPerDouble;
  b.csv_bytes_max = b.trace_rows * columns * kMaxCsvBytesPerValue;
  b.mat_bytes = b.trace_bytes;
  b.plant_substeps_min = b.periods * settings.plant_substeps;
  b.plant_substeps_max =
      settings.adaptive_substeps ? b.periods * settings.max_plant_substeps : b.plant_substeps_min;
  if (b.trace_bytes > max_trace_bytes) {
    // The longest run and the coarsest period that fit, for the message.
    const double max_rows = std::floor(max_trace_bytes / (columns * kBytesPerDouble));
    const double max_duration = (max_rows - 1.0) * period;
    const double min_period = duration / (max_rows - 1.0);
    b.errors.push_back(
        {"simulation.duration_s", duration,
         fmt::format("a traced run of {:g} s at control_period_s = {:g} s records {:.0f} rows x "
                     "{} columns = {} of trace in memory, more than the budget of {}: shorten "
                     "simulation.duration_s to at most {:.6g} s or raise "
                     "simulation.control_period_s to at least {:.6g} s",
                     duration, period, b.trace_rows, b.trace_columns, describe_bytes(b.trace_bytes),
                     describe_bytes(max_trace_bytes), max_duration, min_period)});
  }
  return b;
}

}  // namespace hydrosteer::sim
