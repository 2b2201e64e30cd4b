#pragma once
/// \file
/// The JSON summary of a run (summary.json). Layout:
///   {
///     "format": "hydrosteer-summary-1", "version": "0.1.0", "git_commit": "(40 hex digits, -dirty)",
///     "scenario": {"name", "description", "open_loop"},
///     "settings": {"scenario": {"name", "description"},
///                  "plant": {"fluid": {...}, "cylinder": ..., "load": ..., "valve": ...},
///                  "sensors": {...,"position": {...}, ...}, "actuator": {...},
///                  "simulation": {...}, "reference": {"kind", ...},
///                  "disturbance": {"kind", ..., "on_s", "off_s"},
///                  "controller": {"type", ...gains, "design_plant": {...}} |
///                  "open_loop": {"kind", ...}},
///     "run": {"status", "ok", "message", "stop_time_s", "rows", "controller"},
///     "final_state": {"position_m", "velocity_m_per_s", "pressure1_Pa", "pressure2_Pa",
///                     "spool_position_m", "spool_velocity_m_per_s"},
///     "metrics": {"peak_abs_tracking_error_m", "rms_tracking_error_m",
///                 "peak_abs_command_V", "rms_command_V"},
///     "metrics_windows": {"transient_s", "whole_run": {...}, "after_transient": {...}},
///                                              (every metric, as metrics.json's runs)
///     "step_response": {"reference": {"start_s", "initial_m", "final_m"},
///                      "final_window_s", "settling_band", "settled", "step_start_s",
///                      "initial_value_m", "final_value_m", "rise_time_s", "peak_time_s",
///                      "overshoot_percent", "settling_time_s", "steady_state_error_m"}
///                                              (only for a smooth_step reference:
///                                               analysis/step_response.hpp, true position)
///     "warnings": ["...", ...],
///     "feasibility": {"assessed", "feasible", "findings": [...]},   (with a preflight)
///     "budget": {"trace_rows", "trace_columns", "trace_bytes", "estimated_run_time_s"}
///   }
/// Keys of "settings" are exactly the TOML keys (the walk of sim::tables::scenario_tables(), as
/// the TOML export; the design plant is always stated); a non-finite value (an omitted disturbance
/// window end) is null. The metrics are analysis::MetricsObserver's over the whole run (the one
/// metrics implementation, analysis/metrics.hpp, as `reproduce` reports them): tracking error
/// e = true position - reference, the command u is the voltage that reaches the valve after
/// the D/A stage (applied_voltage_V in the trace).

#include <filesystem>
#include <string>
#include <vector>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/preflight.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::io {

/// A run whose command was saturated during more than this fraction of its samples warns: its
/// tracking then says more about the valve than about the controller.
inline constexpr double kSaturationWarningFraction = 0.05;

/// The warnings of a run, one line each (summary.json "warnings"; simulate prints each to
/// stderr): an infeasible reference (the preflight's FAIL findings; left out with
/// `include_feasibility` false, for a caller that printed it before the run), a failed run,
/// saturation above kSaturationWarningFraction.
[[nodiscard]] std::vector<std::string> run_warnings(const analysis::RunOutcome& outcome,
                                                    const analysis::Preflight* preflight,
                                                    bool include_feasibility = true);

/// One line for the user: how the run ended (the time and the state when it failed); the
/// summary's run.message.
[[nodiscard]] std::string describe_end(const sim::RunResult& result);

/// The run's samples (control instants observed): its trace's rows, or without a trace (a run
/// with nothing to write but the summary) the metrics' sample count, the same number.
[[nodiscard]] std::int64_t run_rows(const analysis::RunOutcome& outcome) noexcept;

/// The summary as JSON text (pretty-printed, 2-space indent).
/// With `preflight`, also what was known before the run: its feasibility finding (the same as
/// `check`'s) and its budget.
[[nodiscard]] std::string summary_json(const sim::Scenario& scenario, const analysis::RunOutcome& outcome,
                                       const analysis::Preflight* preflight = nullptr);

/// The settings part alone (every scenario field by its TOML key).
[[nodiscard]] std::string settings_json(const sim::Scenario& scenario);

/// Writes summary_json to `file`; throws io::OutputError.
void write_summary_json(const std::filesystem::path& file, const sim::Scenario& scenario,
                        const analysis::RunOutcome& outcome, const analysis::Preflight* preflight = nullptr);

}  // namespace hydrosteer::io
