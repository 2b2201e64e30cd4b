#pragma once
/// \file
/// The open-loop "controller" of system identification runs: it plays a voltage profile into
/// the valve instead of closing the loop. The profile is a Reference whose "position" is read
/// as volts, evaluated at the sample time; the command is limited to the valve's input range.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "hydrosteer/control/controller.hpp"
#include "hydrosteer/sim/reference.hpp"

namespace hydrosteer::sim {

class OpenLoopVoltage {
 public:
  static constexpr std::array<std::string_view, 1> kSignalNames{"profile_V"};
  OpenLoopVoltage(Reference profile, double limit_V, double control_period_s)
      : profile_(std::move(profile)), limit_V_(limit_V), period_s_(control_period_s) {}
  void reset() noexcept { last_V_ = 0.0; }
  [[nodiscard]] double control_period_s() const noexcept { return period_s_; }
  /// The profile ignores the measurement, so no sample is ever dropped.
  [[nodiscard]] std::int64_t dropped_samples() const noexcept { return 0; }
  [[nodiscard]] control::Command update(const control::Measurement& m,
                                        const control::ReferenceSample&) noexcept {
    last_V_ = evaluate(profile_, m.time_s).position_m;
    const bool saturated = std::abs(last_V_) > limit_V_;
    return {std::clamp(last_V_, -limit_V_, limit_V_), control::Fault::kNone, saturated};
  }
  [[nodiscard]] std::array<double, 1> signals() const noexcept { return {last_V_}; }

 private:
  Reference profile_;
  double limit_V_;
  double period_s_;
  double last_V_ = 0.0;
};
static_assert(control::ControllerLike<OpenLoopVoltage>);

}  // namespace hydrosteer::sim
