#include "hydrosteer/analysis/step_response.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>

namespace hydrosteer::analysis {

namespace {

/// Time at which the segment (t0, y0) -> (t1, y1) reaches `level` (y0 != y1 assumed by the
/// callers, who pick a segment that straddles it).
double crossing_time(double t0, double y0, double t1, double y1, double level) noexcept {
  if (y1 == y0) return t1;
  return t0 + (t1 - t0) * (level - y0) / (y1 - y0);
}

}  // namespace

StepMetrics step_metrics(std::span<const double> time_s, std::span<const double> response_m,
                         const StepSpec& spec) {
  if (time_s.size() != response_m.size()) {
    throw std::invalid_argument("step_metrics: time and response lengths differ");
  }
  StepMetrics m;
  m.step_start_s = spec.start_s;
  const std::size_t n = time_s.size();
  std::size_t first = 0;  // first sample at or after the step
  while (first < n && time_s[first] < spec.start_s) ++first;
  if (first >= n) return m;
  m.initial_value_m = first > 0 && time_s[first] > spec.start_s
                          ? response_m[first - 1] +
                                (response_m[first] - response_m[first - 1]) *
                                    (spec.start_s - time_s[first - 1]) /
                                    (time_s[first] - time_s[first - 1])
                          : response_m[first];
  const double end = time_s[n - 1];
  const double window_start = end - spec.final_window_s;
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = first; i < n; ++i) {
    if (time_s[i] >= window_start) {
      sum += response_m[i];
      ++count;
    }
  }
  m.final_value_m = sum / static_cast<double>(count);  // count >= 1: the last sample
  m.steady_state_error_m = spec.final_m - m.final_value_m;
  const double h = m.final_value_m - m.initial_value_m;
  if (!(std::abs(h) > 0.0) || !std::isfinite(h)) return m;
  const double direction = h > 0.0 ? 1.0 : -1.0;

  // Rise: the first crossings of the two levels, each interpolated on its segment; the
  // segment before `first` starts at (t_s, y_0).
  const auto first_crossing = [&](double fraction) {
    const double level = m.initial_value_m + fraction * h;
    double t_prev = spec.start_s;
    double y_prev = m.initial_value_m;
    for (std::size_t i = first; i < n; ++i) {
      if (direction * (response_m[i] - level) >= 0.0) {
        return crossing_time(t_prev, y_prev, time_s[i], response_m[i], level);
      }
      t_prev = time_s[i];
      y_prev = response_m[i];
    }
    return StepMetrics::kNaN;
  };
  m.rise_time_s = first_crossing(spec.rise_high) - first_crossing(spec.rise_low);

  std::size_t peak = first;
  for (std::size_t i = first; i < n; ++i) {
    if (direction * response_m[i] > direction * response_m[peak]) peak = i;
  }
  m.peak_time_s = time_s[peak] - spec.start_s;
  m.overshoot_percent =
      100.0 * std::max(0.0, direction * (response_m[peak] - m.final_value_m) / std::abs(h));

  // Settling: the last sample outside the band, then the segment on which the response enters
  // it for good.
  const double band = spec.settling_band * std::abs(h);
  std::size_t last_outside = n;
  for (std::size_t i = n; i-- > first;) {
    if (std::abs(response_m[i] - m.final_value_m) > band) {
      last_outside = i;
      break;
    }
  }
  if (last_outside == n) {  // inside from the first sample on: it entered before it
    m.settling_time_s = time_s[first] - spec.start_s;
    m.settled = true;
    return m;
  }
  if (last_outside + 1 >= n) return m;  // still outside at the end: not settled
  const double y_out = response_m[last_outside];
  const double level = m.final_value_m + (y_out > m.final_value_m ? band : -band);
  m.settling_time_s = crossing_time(time_s[last_outside], y_out, time_s[last_outside + 1],
                                    response_m[last_outside + 1], level) -
                      spec.start_s;
  m.settled = time_s[last_outside] < window_start;
  return m;
}

StepSpec step_spec(const sim::SmoothStepReference& reference, double duration_s) {
  StepSpec spec;
  spec.start_s = reference.start_s;
  spec.initial_m = reference.initial_m;
  spec.final_m = reference.initial_m + reference.height_m;
  spec.final_window_s = std::min(0.5, 0.2 * std::max(0.0, duration_s - reference.start_s));
  return spec;
}

}  // namespace hydrosteer::analysis
