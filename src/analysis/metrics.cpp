#include "hydrosteer/analysis/metrics.hpp"

#include <algorithm>
#include <stdexcept>

namespace hydrosteer::analysis {

void MetricsAccumulator::add(double time_s, double error_m, double reference_m, double command_V,
                             bool saturated) noexcept {
  const double abs_error = std::abs(error_m);
  if (samples_ == 0) {
    first_time_s_ = time_s;
  } else {
    // Trapezoid over the interval since the previous sample.
    iae_m_s_ += 0.5 * (abs_error + last_abs_error_m_) * (time_s - last_time_s_);
    const double increment = command_V - last_command_V_;
    total_variation_V_ += std::abs(increment);
    sum_squared_increment_ += increment * increment;
  }
  ++samples_;
  if (saturated) ++saturated_;
  last_time_s_ = time_s;
  last_abs_error_m_ = abs_error;
  last_command_V_ = command_V;
  peak_abs_error_m_ = std::max(peak_abs_error_m_, abs_error);
  sum_squared_error_ += error_m * error_m;
  max_abs_reference_m_ = std::max(max_abs_reference_m_, std::abs(reference_m));
  peak_abs_command_V_ = std::max(peak_abs_command_V_, std::abs(command_V));
  sum_squared_command_ += command_V * command_V;
}

TrackingMetrics MetricsAccumulator::result() const noexcept {
  TrackingMetrics m;
  m.samples = samples_;
  if (samples_ == 0) return m;
  const double count = static_cast<double>(samples_);
  m.start_s = first_time_s_;
  m.end_s = last_time_s_;
  m.peak_abs_error_m = peak_abs_error_m_;
  m.rmse_m = std::sqrt(sum_squared_error_ / count);
  m.max_abs_reference_m = max_abs_reference_m_;
  m.nrmse = max_abs_reference_m_ > 0.0 ? m.rmse_m / max_abs_reference_m_
                                       : std::numeric_limits<double>::quiet_NaN();
  m.iae_m_s = iae_m_s_;
  m.peak_abs_command_V = peak_abs_command_V_;
  m.rms_command_V = std::sqrt(sum_squared_command_ / count);
  const double span = last_time_s_ - first_time_s_;
  m.command_total_variation_V_per_s =
      span > 0.0 ? total_variation_V_ / span : std::numeric_limits<double>::quiet_NaN();
  m.command_increment_rms_V = samples_ > 1 ? std::sqrt(sum_squared_increment_ / (count - 1.0))
                                           : std::numeric_limits<double>::quiet_NaN();
  m.saturated_fraction = static_cast<double>(saturated_) / count;
  return m;
}

void MetricsObserver::on_tick(const sim::TickRecord& tick, std::span<const double>) noexcept {
  const double error = tick.state.position() - tick.reference.position_m;
  const double reference = tick.reference.position_m;
  whole_.add(tick.time_s, error, reference, tick.applied_voltage_V, tick.command.saturated);
  if (tick.time_s >= transient_s_) {
    after_.add(tick.time_s, error, reference, tick.applied_voltage_V, tick.command.saturated);
  }
}

RunMetrics MetricsObserver::result() const noexcept {
  return RunMetrics{transient_s_, whole_.result(), after_.result()};
}

double settling_time(std::span<const double> time_s, std::span<const double> signal,
                     const SettlingSpec& spec) {
  if (time_s.size() != signal.size()) {
    throw std::invalid_argument("settling_time: time and signal lengths differ");
  }
  if (signal.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double end = time_s.back();
  double sum = 0.0;
  std::size_t count = 0;
  double lo = signal.front();
  double hi = signal.front();
  for (std::size_t i = 0; i < signal.size(); ++i) {
    lo = std::min(lo, signal[i]);
    hi = std::max(hi, signal[i]);
    if (time_s[i] >= end - spec.final_window_s) {
      sum += signal[i];
      ++count;
    }
  }
  // A constant signal has settled from the start; its mean may differ from it by rounding,
  // which a zero band would otherwise call an excursion at the last sample.
  if (hi == lo) return time_s.front();
  const double final_value = sum / static_cast<double>(count);
  const double band = std::max(spec.absolute_band, spec.relative_band * (hi - lo));
  // Walk back from the end to the last sample outside the band.
  for (std::size_t i = signal.size(); i-- > 0;) {
    if (std::abs(signal[i] - final_value) > band) {
      return i + 1 < signal.size() ? time_s[i + 1] : time_s[i];
    }
  }
  return time_s.front();
}

RunHealth run_health(const TrackingMetrics& m) noexcept {
  const bool calm = m.command_increment_rms_V < kOscillationIncrement_V;  // false for NaN
  if (calm) return RunHealth::kHealthy;
  return m.saturated_fraction >= kLimitCycleSaturatedFraction ? RunHealth::kSaturatedLimitCycle
                                                              : RunHealth::kOscillating;
}

const char* to_string(RunHealth health) noexcept {
  switch (health) {
    case RunHealth::kHealthy: return "healthy";
    case RunHealth::kOscillating: return "oscillating";
    case RunHealth::kSaturatedLimitCycle: return "saturated_limit_cycle";
  }
  return "unknown";
}

}  // namespace hydrosteer::analysis
