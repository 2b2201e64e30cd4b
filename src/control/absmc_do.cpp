#include "hydrosteer/control/absmc_do.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hydrosteer/control/backstepping_errors.hpp"
#include "hydrosteer/control/controller.hpp"
#include "hydrosteer/control/gain_validation.hpp"
#include "hydrosteer/control/signal_math.hpp"

namespace hydrosteer::control {

static_assert(ControllerLike<AbsmcDo>);

AbsmcDo::AbsmcDo(const AbsmcDoGains& gains, const model::PlantParameters& nominal,
                 double control_period_s, const MeasurementRange& range)
    : gains_(gains),
      core_(gains, nominal, control_period_s, range),
      observer_(gains.observer(), control_period_s, gains.observer_substeps) {
  require_gains_within_bounds(gains);
  core_.require_invertible_design_model(AbsmcDoGains::kTypeName);
}

void AbsmcDo::reset() noexcept {
  restart();
  core_.reset_dropped_samples();
}

void AbsmcDo::restart() noexcept {
  core_.reset();
  observer_.reset();
  switching_held_ = false;
  last_switching_m_per_s3_ = 0.0;
  last_known_rate_ = 0.0;
  signals_.fill(0.0);
}

bool AbsmcDo::set_gains(const AbsmcDoGains& gains) noexcept {
  if (!gains_within_bounds(gains) || gains.observer_substeps != gains_.observer_substeps ||
      !BacksteppingCore::same_estimator(gains_, gains)) {
    return false;
  }
  gains_ = gains;
  observer_.set_gains(gains.observer());
  return true;
}

std::array<double, AbsmcDo::kStateSize> AbsmcDo::state() const noexcept {
  std::array<double, kStateSize> x{};
  const auto estimator = core_.estimator_state();
  const auto eso = observer_.state();
  std::copy(estimator.begin(), estimator.end(), x.begin());
  std::copy(eso.begin(), eso.end(), x.begin() + estimator.size());
  core_.read_predictor_state(std::span<double>(x).subspan(estimator.size() + eso.size()));
  return x;
}

void AbsmcDo::set_state(const std::array<double, kStateSize>& x) noexcept {
  std::array<double, StateEstimator::kStateSize> estimator{};
  std::copy(x.begin(), x.begin() + estimator.size(), estimator.begin());
  core_.set_estimator_state(estimator);
  observer_.set_state({x[estimator.size()], x[estimator.size() + 1]});
  core_.write_predictor_state(std::span<const double>(x).subspan(estimator.size() + 2));
}

bool AbsmcDo::hold_switching(bool hold) noexcept {
  const bool jumps =
      gains_.sign_function == SignFunction::kExact && gains_.switching_gain_m_per_s3 > 0.0;
  switching_held_ = hold && jumps;
  return jumps;
}

double AbsmcDo::switching(double s) const noexcept {
  if (switching_held_) return last_switching_m_per_s3_;
  const double direction = gains_.sign_function == SignFunction::kExact
                               ? sign(s)
                               : saturated_sign(s, gains_.boundary_layer_width_m_per_s2);
  return gains_.switching_gain_m_per_s3 * direction;
}

double AbsmcDo::input_gain(double sign_u, double load_pressure_Pa) const noexcept {
  return core_.input_gain(sign_u, load_pressure_Pa, gains_.min_radicand_fraction);
}

Command AbsmcDo::update(const Measurement& m, const ReferenceSample& r) noexcept {
  Measurement seen = m;
  ReferenceSample aim = r;
  core_.predict(seen, aim);
  const Command command = update_law(seen, aim);
  core_.record(command.voltage_V, r);
  return command;
}

Command AbsmcDo::update_law(const Measurement& m, const ReferenceSample& r) noexcept {
  Command command;
  const BacksteppingCore::Opening opening = core_.open(m, r, gains_);
  if (opening.fault != Fault::kNone) {
    // A dropped sample: no s to correct with, so the ESO predicts with the last known rate
    // phi (the held command's), and the last command is held.
    observer_.predict(last_known_rate_);
    return core_.held(opening.fault);
  }
  const StateEstimate& x = opening.x;
  const BacksteppingErrors& e = opening.e;
  const double load_pressure_Pa = opening.load_pressure_Pa;
  const double s = gains_.c1_per_s2 * e.e1 + gains_.c2_per_s * e.e2 + e.e3;  // eq. (18)
  observer_.prime(s);
  const double f0 = core_.design_model().drift(x.position_m, x.velocity_m_per_s, x.acceleration_m_per_s2);
  // Everything in s' that the model knows, except g0 u (eq. 20).
  const double known = gains_.c1_per_s2 * e.de1 + gains_.c2_per_s * e.de2 + f0 - e.da2;
  const double switching_term = switching(s);
  last_switching_m_per_s3_ = switching_term;
  const double reaching = -switching_term - gains_.k3_per_s * s;  // eq. (19)
  const double numerator = reaching - known - observer_.z2();   // g0 u, eq. (21) corrected
  const double g0 = input_gain(sign(numerator), load_pressure_Pa);
  const double unsaturated = numerator / g0;
  if (!is_finite(unsaturated) || !is_finite(observer_.z2())) {
    restart();
    command.fault = Fault::kNonFiniteComputation;
    return command;
  }
  const double limit = gains_.output_limit_V;
  command.voltage_V = clamp_symmetric(unsaturated, limit);
  command.saturated = command.voltage_V != unsaturated;
  core_.remember(command);

  signals_ = {e.e1, e.e2, e.e3, s, observer_.z1(), observer_.z2(), x.velocity_m_per_s,
              x.acceleration_m_per_s2, g0, unsaturated, switching_term};

  // The observer sees the input actually applied (saturated), so it stays consistent when the
  // valve saturates.
  const double applied_gain = input_gain(sign(command.voltage_V), load_pressure_Pa);
  last_known_rate_ = known + applied_gain * command.voltage_V;
  observer_.propagate(s, last_known_rate_);
  return command;
}

}  // namespace hydrosteer::control
