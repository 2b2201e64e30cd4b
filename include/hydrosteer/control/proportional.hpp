#pragma once
/// \file
/// Proportional position controller u = k_p (r - y), limited to the valve's range. The simplest
/// closed loop, used as a smoke test of the simulator and for identification runs.

#include <array>
#include <string_view>

#include "hydrosteer/control/types.hpp"

namespace hydrosteer::control {

struct ProportionalGains {
  double proportional_V_per_m = 400.0;  ///< k_p, V/m
  double output_limit_V = 10.0;         ///< |u| <= limit, V
};

class Proportional {
 public:
  static constexpr std::array<std::string_view, 1> kSignalNames{"error_m"};

  /// Throws std::invalid_argument for a negative or non-finite gain or a non-positive limit.
  explicit Proportional(const ProportionalGains& gains = {}, const MeasurementRange& range = {});

  void reset() noexcept { error_m_ = 0.0; }
  [[nodiscard]] Command update(const Measurement& m, const ReferenceSample& r) noexcept;
  [[nodiscard]] std::array<double, 1> signals() const noexcept { return {error_m_}; }
  [[nodiscard]] const ProportionalGains& gains() const noexcept { return gains_; }

 private:
  ProportionalGains gains_;
  MeasurementRange range_;
  double error_m_ = 0.0;
};

}  // namespace hydrosteer::control
