#include "hydrosteer/control/proportional.hpp"

#include <stdexcept>

#include "hydrosteer/control/controller.hpp"

namespace hydrosteer::control {

static_assert(ControllerLike<Proportional>);

const char* to_string(Fault fault) noexcept {
  switch (fault) {
    case Fault::kNone: return "none";
    case Fault::kNonFiniteMeasurement: return "non_finite_measurement";
    case Fault::kOutOfRangeMeasurement: return "out_of_range_measurement";
    case Fault::kNonFiniteComputation: return "non_finite_computation";
  }
  return "unknown";
}

Proportional::Proportional(const ProportionalGains& gains, double control_period_s,
                           const MeasurementRange& range)
    : gains_(gains), period_s_(control_period_s), range_(range) {
  if (!(control_period_s > 0.0) || !is_finite(control_period_s)) {
    throw std::invalid_argument("proportional: control period must be finite and > 0 s");
  }
  if (!is_finite(gains.proportional_V_per_m) || gains.proportional_V_per_m < 0.0) {
    throw std::invalid_argument("proportional gain must be finite and >= 0 V/m");
  }
  if (!is_finite(gains.output_limit_V) || gains.output_limit_V <= 0.0) {
    throw std::invalid_argument("output limit must be finite and > 0 V");
  }
}

Command Proportional::update(const Measurement& m, const ReferenceSample& r) noexcept {
  Command command;
  command.fault = screen(m, r, range_);
  if (command.fault != Fault::kNone) {  // a dropped sample: hold the last command
    ++dropped_samples_;
    return held_command(last_command_, command.fault);
  }
  error_m_ = r.position_m - m.position_m;
  const double raw = gains_.proportional_V_per_m * error_m_;
  const double limit = gains_.output_limit_V;
  command.saturated = raw > limit || raw < -limit;
  command.voltage_V = raw > limit ? limit : (raw < -limit ? -limit : raw);
  last_command_ = command;
  return command;
}

}  // namespace hydrosteer::control
