#pragma once
/// \file
/// What a run will take, known from its settings before it starts (issue 9): control periods,
/// trace rows and bytes, plant sub-steps. Every product is computed in double precision, so no
/// admissible duration, period or sub-step count can overflow an integer; a run whose trace
/// would not fit the memory budget is refused with the keys to change (the trace is kept in
/// memory and written at the end, it is not streamed: docs/cli.md, "Guarantees").

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hydrosteer/model/parameter_table.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::sim {

/// The largest period count handled: 2^53, below which every integer is a double. (Far beyond
/// any run that fits a memory budget; it keeps k * T_c and the row count exact.)
inline constexpr double kMaxPeriodCount = 9007199254740992.0;

/// The refusal of a run of more than kMaxPeriodCount control periods (keyed
/// simulation.control_period_s, the one place its words are written), or nullopt.
[[nodiscard]] std::optional<FieldError> period_count_error(double duration_s,
                                                           double control_period_s);

/// Bytes per value of trace.csv at most: the shortest round-trip text of a double ("{}") is at
/// most 24 characters ("-2.2250738585072014e-308"), plus the separator.
inline constexpr double kMaxCsvBytesPerValue = 25.0;

struct RunBudget {
  double periods = 0.0;             ///< K = round(duration / T_c)
  double trace_rows = 0.0;          ///< K + 1 control instants
  std::size_t trace_columns = 0;    ///< fixed columns + the controller's signals
  double trace_bytes = 0.0;         ///< the trace in memory: rows x columns x 8
  double csv_bytes_max = 0.0;       ///< trace.csv at most (kMaxCsvBytesPerValue per value)
  double mat_bytes = 0.0;           ///< trace.mat: the same doubles, uncompressed
  double plant_substeps_min = 0.0;  ///< K * plant_substeps
  double plant_substeps_max = 0.0;  ///< K * max_plant_substeps when adaptive, else the minimum
  double max_trace_bytes = 0.0;     ///< the budget these were checked against
  /// Why the run cannot be done (keys are TOML paths); empty: it fits.
  std::vector<FieldError> errors;
  [[nodiscard]] bool fits() const noexcept { return errors.empty(); }
};

/// The budget of a traced run with `controller_signals` extra trace columns, checked against
/// `max_trace_bytes` of memory for the trace. Never throws; settings outside their own bounds
/// (duration <= 0, ...) are reported as errors too.
[[nodiscard]] RunBudget run_budget(const SimulationSettings& settings,
                                   std::size_t controller_signals, double max_trace_bytes);

/// "2.5 GiB", "1.2 MiB", "312 bytes".
[[nodiscard]] std::string describe_bytes(double bytes);

}  // namespace hydrosteer::sim
