#pragma once
/// \file
/// Tracking and command metrics of one closed-loop run, accumulated online.
///
/// `MetricsAccumulator` takes one sample per control instant and keeps running sums only, so
/// adding a sample allocates nothing and takes constant time (it can sit in the simulator's
/// observer path). `MetricsObserver` feeds two accumulators from the simulator's TickRecord:
/// one over the whole run and one after a stated transient window (the first samples of a run
/// are dominated by the start from rest, which the paper's figures do not weigh separately).
///
/// Definitions (e_k = y_k - r_k, the true piston position minus the reference, at the control
/// instants t_k, k = 0..K; u_k the voltage that reaches the valve after the D/A stage):
///   peak error     max_k |e_k|                                                   m
///   RMSE           sqrt( (1/L) sum_k e_k^2 ), L samples                          m
///   NRMSE          RMSE / max_k |r_k|   (paper eq. 36 corrected: the square root covers the
///                  mean square only, not the division by the peak reference)    1
///   IAE            trapezoidal integral of |e| over the samples                  m*s
///   peak command   max_k |u_k|                                                   V
///   RMS command    sqrt( (1/L) sum_k u_k^2 )                                     V
///   chattering     total variation per second: sum_k |u_k - u_{k-1}| / (t_last - t_first) V/s
///   increment RMS  sqrt( mean (u_k - u_{k-1})^2 ): the command's high-frequency energy (a first
///                  difference is a high-pass filter with gain 2 sin(pi f T) at frequency f)  V
///   saturation     fraction of samples at which the controller reported saturation     1

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <tuple>

#include "hydrosteer/model/parameter_table.hpp"
#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::analysis {

/// Metrics of one window of a run. Fields are NaN when the window held no sample.
struct TrackingMetrics {
  std::int64_t samples = 0;
  double start_s = std::numeric_limits<double>::quiet_NaN();  ///< first sample's time
  double end_s = std::numeric_limits<double>::quiet_NaN();    ///< last sample's time
  double peak_abs_error_m = std::numeric_limits<double>::quiet_NaN();
  double rmse_m = std::numeric_limits<double>::quiet_NaN();
  double max_abs_reference_m = std::numeric_limits<double>::quiet_NaN();
  double nrmse = std::numeric_limits<double>::quiet_NaN();  ///< RMSE / max|r| (eq. 36 corrected)
  double iae_m_s = std::numeric_limits<double>::quiet_NaN();
  double peak_abs_command_V = std::numeric_limits<double>::quiet_NaN();
  double rms_command_V = std::numeric_limits<double>::quiet_NaN();
  double command_total_variation_V_per_s = std::numeric_limits<double>::quiet_NaN();
  double command_increment_rms_V = std::numeric_limits<double>::quiet_NaN();
  double saturated_fraction = std::numeric_limits<double>::quiet_NaN();
};

/// Whether a run that completed did what a controller should (issue 24): a loop can run to
/// its end while its command swings between the valve's limits (the tuned ABSMC-DO on a
/// 300 rad/s spool: 47 % of the samples saturated, 6.2 V of command-increment RMS), which no
/// RMSE alone says. Judged on the metrics after the transient:
///   - oscillating: command-increment RMS >= kOscillationIncrement_V, more than three times
///     the 0.3 V dither a proportional valve is rated to carry (tuning.hpp,
///     kValveIncrementLimit_V): the command's energy is far above what the spool follows;
///   - saturated limit cycle: oscillating with at least kLimitCycleSaturatedFraction of the
///     samples at the command limit.
/// A failed run (not completed) has no health: its status says what happened.
enum class RunHealth { kHealthy, kOscillating, kSaturatedLimitCycle };
inline constexpr double kOscillationIncrement_V = 1.0;
inline constexpr double kLimitCycleSaturatedFraction = 0.05;

/// The health of a completed run from its after-transient metrics (a metric that is not
/// finite counts as oscillating: nothing shows the command is calm).
[[nodiscard]] RunHealth run_health(const TrackingMetrics& after_transient) noexcept;
/// "healthy", "oscillating", "saturated_limit_cycle".
[[nodiscard]] const char* to_string(RunHealth health) noexcept;

}  // namespace hydrosteer::analysis

namespace hydrosteer {

/// The metrics of a window, described once: metrics.json, summary.json, the campaign's SQLite
/// columns (whole_run_<key>, after_transient_<key> of every kMetric row), Python's
/// metrics dicts and docs/campaigns.md's list all walk these rows.
template <>
struct Describe<analysis::TrackingMetrics> {
  using S = analysis::TrackingMetrics;
  static constexpr auto fields = std::tuple{
      HYDROSTEER_MEASURE(samples, "1", MeasureRole::kMetric, "Samples L in the window."),
      HYDROSTEER_MEASURE(start_s, "s", MeasureRole::kWindow, "Time of the window's first sample."),
      HYDROSTEER_MEASURE(end_s, "s", MeasureRole::kWindow, "Time of the window's last sample."),
      HYDROSTEER_MEASURE(peak_abs_error_m, "m", MeasureRole::kMetric, "Peak error max |e_k|."),
      HYDROSTEER_MEASURE(rmse_m, "m", MeasureRole::kMetric, "RMSE sqrt(mean e_k^2)."),
      HYDROSTEER_MEASURE(max_abs_reference_m, "m", MeasureRole::kMetric,
                         "Peak reference max |r_k|."),
      HYDROSTEER_MEASURE(nrmse, "1", MeasureRole::kMetric,
                         "RMSE / max |r_k| (eq. 36 corrected)."),
      HYDROSTEER_MEASURE(iae_m_s, "m s", MeasureRole::kMetric,
                         "Trapezoidal integral of |e| over the samples."),
      HYDROSTEER_MEASURE(peak_abs_command_V, "V", MeasureRole::kMetric,
                         "Peak command max |u_k|."),
      HYDROSTEER_MEASURE(rms_command_V, "V", MeasureRole::kMetric, "RMS command."),
      HYDROSTEER_MEASURE(command_total_variation_V_per_s, "V/s", MeasureRole::kMetric,
                         "Chattering: sum |u_k - u_{k-1}| / (t_last - t_first)."),
      HYDROSTEER_MEASURE(command_increment_rms_V, "V", MeasureRole::kMetric,
                         "RMS of the command's first difference u_k - u_{k-1}."),
      HYDROSTEER_MEASURE(saturated_fraction, "1", MeasureRole::kMetric,
                         "Fraction of samples at which the controller reported saturation."),
  };
};

}  // namespace hydrosteer

namespace hydrosteer::analysis {

/// Running sums for one window. `add` is noexcept, allocation-free and O(1).
class MetricsAccumulator {
 public:
  void reset() noexcept { *this = MetricsAccumulator{}; }
  void add(double time_s, double error_m, double reference_m, double command_V,
           bool saturated) noexcept;
  [[nodiscard]] TrackingMetrics result() const noexcept;
  [[nodiscard]] std::int64_t samples() const noexcept { return samples_; }

 private:
  std::int64_t samples_ = 0;
  std::int64_t saturated_ = 0;
  double first_time_s_ = 0.0;
  double last_time_s_ = 0.0;
  double last_abs_error_m_ = 0.0;
  double last_command_V_ = 0.0;
  double peak_abs_error_m_ = 0.0;
  double sum_squared_error_ = 0.0;
  double max_abs_reference_m_ = 0.0;
  double iae_m_s_ = 0.0;
  double peak_abs_command_V_ = 0.0;
  double sum_squared_command_ = 0.0;
  double total_variation_V_ = 0.0;
  double sum_squared_increment_ = 0.0;
};

/// Both windows of one run.
struct RunMetrics {
  double transient_s = 0.0;        ///< samples with t >= transient_s enter `after_transient`
  TrackingMetrics whole_run;
  TrackingMetrics after_transient;
};

/// Simulator observer (see sim::Simulator::run) that accumulates RunMetrics online.
class MetricsObserver {
 public:
  explicit MetricsObserver(double transient_s = 0.5) noexcept : transient_s_(transient_s) {}
  void on_tick(const sim::TickRecord& tick, std::span<const double> signals) noexcept;
  [[nodiscard]] RunMetrics result() const noexcept;
  void reset() noexcept {
    whole_.reset();
    after_.reset();
  }

 private:
  double transient_s_;
  MetricsAccumulator whole_;
  MetricsAccumulator after_;
};

/// Settling of a slowly converging signal (an adaptive estimate, an observer output): the
/// earliest time after which the signal stays inside a band around its final value.
/// The final value is the mean over the last `final_window_s` of the record; the band's
/// half-width is max(absolute_band, relative_band * (max - min of the signal)). Returns NaN
/// for an empty record and the record's first time when the signal never leaves the band.
struct SettlingSpec {
  double final_window_s = 0.5;
  double relative_band = 0.05;
  double absolute_band = 0.0;
};
[[nodiscard]] double settling_time(std::span<const double> time_s, std::span<const double> signal,
                                   const SettlingSpec& spec = {});

}  // namespace hydrosteer::analysis
