#pragma once
/// \file
/// Running peak and RMS tracking error: the metrics a closed-loop run must produce, computed in
/// the observer without storing the trace (O(1) memory whatever the run's length).

#include <cmath>
#include <cstdint>
#include <span>

#include "hydrosteer/sim/simulator.hpp"

namespace hydrosteer::bench {

struct TrackingErrorObserver {
  double peak_abs_error_m = 0.0;
  double sum_squared_error_m2 = 0.0;
  std::int64_t samples = 0;

  void on_tick(const sim::TickRecord& record, std::span<const double>) noexcept {
    const double error = record.reference.position_m - record.state.position();
    const double magnitude = std::abs(error);
    if (magnitude > peak_abs_error_m) peak_abs_error_m = magnitude;
    sum_squared_error_m2 += error * error;
    ++samples;
  }
  [[nodiscard]] double rms_error_m() const noexcept {
    return samples > 0 ? std::sqrt(sum_squared_error_m2 / static_cast<double>(samples)) : 0.0;
  }
};

}  // namespace hydrosteer::bench
