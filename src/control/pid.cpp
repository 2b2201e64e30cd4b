#include "hydrosteer/control/pid.hpp"

#include <stdexcept>
#include <string>

#include "hydrosteer/control/controller.hpp"
#include "hydrosteer/control/gain_validation.hpp"
#include "hydrosteer/control/signal_math.hpp"

namespace hydrosteer::control {

static_assert(ControllerLike<Pid>);

std::vector<FieldError> validate(const PidGains& gains, double control_period_s) {
  std::vector<FieldError> errors = bound_errors(gains);
  for (auto& e : validate(predictor_settings(gains), control_period_s))
    errors.push_back(std::move(e));
  if (gains.tracking_time_constant_s < control_period_s) {
    // The sampled back-calculation I += T (u_sat - u_raw) / T_t overshoots for T_t < T.
    errors.push_back({"tracking_time_constant_s", gains.tracking_time_constant_s,
                      fmt::format("tracking_time_constant_s must be >= the control period "
                                  "simulation.control_period_s = {:g} s (the sampled "
                                  "back-calculation overshoots for T_t < T_c)",
                                  control_period_s)});
  }
  return errors;
}

namespace {
double checked_period(const PidGains& gains, double control_period_s) {
  if (!(control_period_s > 0.0) || !is_finite(control_period_s)) {
    throw std::invalid_argument("pid: control period must be finite and > 0 s");
  }
  throw_if_invalid(PidGains::kTypeName, validate(gains, control_period_s));
  return control_period_s;
}
}  // namespace

Pid::Pid(const PidGains& gains, double control_period_s, const MeasurementRange& range)
    : Pid(gains, model::PlantParameters{}, control_period_s, range) {
  if (predictor_.active()) {
    throw std::invalid_argument(
        "pid: the measurement predictor needs the nominal plant (the constructor with it)");
  }
}

Pid::Pid(const PidGains& gains, const model::PlantParameters& nominal, double control_period_s,
         const MeasurementRange& range)
    : gains_(gains),
      period_s_(checked_period(gains, control_period_s)),
      range_(range),
      predictor_(predictor_settings(gains), nominal, control_period_s) {}

Command Pid::update(const Measurement& m, const ReferenceSample& r) noexcept {
  Measurement seen = m;
  ReferenceSample aim = r;
  predictor_.predict(seen, aim);
  const Command command = update_law(seen, aim);
  predictor_.record(command.voltage_V, r);
  return command;
}

std::array<double, Pid::kStateSize> Pid::state() const noexcept {
  std::array<double, kStateSize> x{};
  x[0] = previous_position_m_;
  x[1] = filtered_velocity_m_per_s_;
  x[2] = integral_V_;
  predictor_.read_state(std::span<double>(x).subspan(3));
  return x;
}

void Pid::set_state(const std::array<double, kStateSize>& x) noexcept {
  previous_position_m_ = x[0];
  filtered_velocity_m_per_s_ = x[1];
  integral_V_ = x[2];
  predictor_.write_state(std::span<const double>(x).subspan(3));
  primed_ = true;
  preset_pending_ = false;
}

void Pid::reset() noexcept {
  predictor_.reset();
  primed_ = false;
  preset_pending_ = false;
  previous_position_m_ = 0.0;
  last_reference_velocity_m_per_s_ = 0.0;
  last_reference_acceleration_m_per_s2_ = 0.0;
  filtered_velocity_m_per_s_ = 0.0;
  integral_V_ = 0.0;
  last_output_V_ = 0.0;
  last_command_ = {};
  dropped_samples_ = 0;
  error_m_ = proportional_V_ = derivative_V_ = unsaturated_V_ = 0.0;
}

bool Pid::set_gains(const PidGains& gains) noexcept {
  if (!gains_within_bounds(gains) || gains.tracking_time_constant_s < period_s_ ||
      !same_predictor(gains, gains_)) {
    return false;
  }
  gains_ = gains;
  if (primed_) {
    // Bumpless: choose I so that the new gains give the last applied output at the last
    // sample: u_last = K_p' e_last + I' - K_d' v_f + K_v' r'_last + K_a' r''_last.
    const double derivative = -gains_.derivative_V_s_per_m * filtered_velocity_m_per_s_;
    integral_V_ = last_output_V_ - gains_.proportional_V_per_m * error_m_ - derivative -
                  feedforward(last_reference_velocity_m_per_s_,
                              last_reference_acceleration_m_per_s2_);
  }
  return true;
}

void Pid::preset_output(double output_V) noexcept {
  if (!is_finite(output_V)) return;
  preset_pending_ = true;
  preset_V_ = clamp_symmetric(output_V, gains_.output_limit_V);
}

Command Pid::update_law(const Measurement& m, const ReferenceSample& r) noexcept {
  Command command;
  command.fault = screen(m, r, range_);
  if (command.fault != Fault::kNone) {
    // A dropped sample: hold the last command and the integrator; the derivative filter holds
    // its velocity and the position it differences against is predicted with it, so the next
    // good sample's difference spans one period again (no skipped period, no derivative kick).
    ++dropped_samples_;
    if (primed_) previous_position_m_ += period_s_ * filtered_velocity_m_per_s_;
    return held_command(last_command_, command.fault);
  }

  const double y = m.position_m;
  const double tf = gains_.derivative_filter_time_constant_s;
  if (primed_) {
    // Backward Euler of T_f v_f' + v_f = y': v_f,k = (T_f v_f,k-1 + (y_k - y_k-1)) / (T_f + T).
    filtered_velocity_m_per_s_ =
        (tf * filtered_velocity_m_per_s_ + (y - previous_position_m_)) / (tf + period_s_);
  } else {
    filtered_velocity_m_per_s_ = 0.0;
  }
  previous_position_m_ = y;
  primed_ = true;

  error_m_ = r.position_m - y;
  proportional_V_ = gains_.proportional_V_per_m * error_m_;
  derivative_V_ = -gains_.derivative_V_s_per_m * filtered_velocity_m_per_s_;
  last_reference_velocity_m_per_s_ = r.velocity_m_per_s;
  last_reference_acceleration_m_per_s2_ = r.acceleration_m_per_s2;
  const double feedforward_V = feedforward(r.velocity_m_per_s, r.acceleration_m_per_s2);
  if (preset_pending_) {
    integral_V_ = preset_V_ - proportional_V_ - derivative_V_ - feedforward_V;
    preset_pending_ = false;
  }
  unsaturated_V_ = proportional_V_ + integral_V_ + derivative_V_ + feedforward_V;
  const double limit = gains_.output_limit_V;
  double output = clamp_symmetric(unsaturated_V_, limit);
  if (!is_finite(unsaturated_V_) || !is_finite(integral_V_)) {
    const std::int64_t dropped = dropped_samples_;
    reset();
    dropped_samples_ = dropped;  // the restart is not a new run
    command.fault = Fault::kNonFiniteComputation;
    return command;
  }
  command.saturated = output != unsaturated_V_;

  // Integrator update for the next sample.
  const double increment = gains_.integral_V_per_m_s * error_m_;
  switch (gains_.anti_windup) {
    case AntiWindup::kNone:
      integral_V_ += period_s_ * increment;
      break;
    case AntiWindup::kConditional:
      // Stop integrating while saturated and the error drives further into the limit.
      if (!(command.saturated && sign(increment) == sign(unsaturated_V_))) {
        integral_V_ += period_s_ * increment;
      }
      break;
    case AntiWindup::kBackCalculation:
      integral_V_ += period_s_ * (increment +
                                  (output - unsaturated_V_) / gains_.tracking_time_constant_s);
      break;
  }
  last_output_V_ = output;
  command.voltage_V = output;
  last_command_ = command;
  return command;
}

}  // namespace hydrosteer::control
