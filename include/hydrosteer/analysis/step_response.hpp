#pragma once
/// \file
/// Step-response metrics of a recorded response (the figures a servo engineer reads off a step
/// test): rise time, overshoot, settling time and steady-state error.
///
/// Definitions (the conventions of MATLAB's and Octave's `stepinfo`, so the numbers compare
/// with theirs), for a step of the reference at t_s from r_0 to r_f and a response y(t) sampled
/// at t_i:
///   y_0        the response at t_s (linear interpolation between the samples around it)
///   y_inf      the final value: the mean of y over the last `final_window_s` of the record
///   h          y_inf - y_0, the response's own step (its sign is the step's direction)
///   rise time  t_90 - t_10, the first times after t_s at which y crosses y_0 + 0.1 h and
///              y_0 + 0.9 h (linear interpolation between samples)                     s
///   overshoot  100 max(0, (y_peak - y_inf) / h), y_peak the extreme of y after t_s in the
///              step's direction                                                       %
///   settling   the time, from t_s, after which |y - y_inf| <= band |h| holds to the end of
///              the record (band = 2 %; the crossing interpolated)                     s
///   steady-state error  r_f - y_inf                                                   m
/// The reference's own shape (a smooth step's filter) is part of what is measured: the metrics
/// describe the response to the reference as given, timed from the step's start.
///
/// `settled` is false when the response was still outside the band inside the final window
/// (the record is too short for its final value: the settling time is then not meaningful).
/// Fields are NaN when they cannot be computed (no sample after t_s, h == 0, a crossing never
/// reached).
///
/// The fields are one flat struct of doubles and one flag, each with its unit in its name, so
/// that a field table can list them one line each.

#include <array>
#include <limits>
#include <span>
#include <string_view>
#include <utility>

#include "hydrosteer/sim/reference.hpp"

namespace hydrosteer::analysis {

struct StepSpec {
  double start_s = 0.0;          ///< t_s: when the reference steps
  double initial_m = 0.0;        ///< r_0, the reference before the step
  double final_m = 0.0;          ///< r_f, the reference after the step
  double final_window_s = 0.5;   ///< y_inf is the mean over the record's last final_window_s
  double settling_band = 0.02;   ///< fraction of |h| (2 %)
  double rise_low = 0.1;         ///< rise time from this fraction of h ...
  double rise_high = 0.9;        ///< ... to this one
};

struct StepMetrics {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double step_start_s = kNaN;          ///< t_s
  double initial_value_m = kNaN;       ///< y_0
  double final_value_m = kNaN;         ///< y_inf
  double rise_time_s = kNaN;           ///< t_90 - t_10
  double peak_time_s = kNaN;           ///< time of y_peak from t_s
  double overshoot_percent = kNaN;     ///< 100 max(0, (y_peak - y_inf) / h)
  double settling_time_s = kNaN;       ///< from t_s into the band for good
  double steady_state_error_m = kNaN;  ///< r_f - y_inf
  bool settled = false;                ///< inside the band over the whole final window
};

/// The numeric fields by name (the one list summary.json, Python and `compare` read).
inline constexpr std::array<std::pair<std::string_view, double StepMetrics::*>, 8> kStepMetricFields{{
    {"step_start_s", &StepMetrics::step_start_s},
    {"initial_value_m", &StepMetrics::initial_value_m},
    {"final_value_m", &StepMetrics::final_value_m},
    {"rise_time_s", &StepMetrics::rise_time_s},
    {"peak_time_s", &StepMetrics::peak_time_s},
    {"overshoot_percent", &StepMetrics::overshoot_percent},
    {"settling_time_s", &StepMetrics::settling_time_s},
    {"steady_state_error_m", &StepMetrics::steady_state_error_m},
}};

/// The metrics of y(t) for the step `spec`. `time_s` must increase; throws
/// std::invalid_argument when the two spans differ in length.
[[nodiscard]] StepMetrics step_metrics(std::span<const double> time_s,
                                       std::span<const double> response_m,
                                       const StepSpec& spec);

/// The step of a smooth-step reference over a run of `duration_s`: from initial_m to
/// initial_m + height_m at start_s; the final value is the mean over the last
/// min(0.5 s, 20 % of the time after the step).
[[nodiscard]] StepSpec step_spec(const sim::SmoothStepReference& reference, double duration_s);

}  // namespace hydrosteer::analysis
