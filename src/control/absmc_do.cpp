#include "hydrosteer/control/absmc_do.hpp"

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
      model_(model::DesignModel::from(nominal)),
      period_s_(control_period_s),
      range_(range),
      estimator_(gains.state_acquisition, gains.differentiator_lipschitz_m_per_s2,
                 gains.observer_bandwidth_rad_per_s, nominal,
                 control_period_s),
      observer_(gains.observer(), control_period_s, gains.observer_substeps) {
  require_gains_within_bounds(gains);
  if (!(model_.nominal_input_gain() > 0.0) || !is_finite(model_.nominal_input_gain())) {
    throw std::invalid_argument("absmc-do: the nominal plant has no positive input gain g0");
  }
}

void AbsmcDo::reset() noexcept {
  estimator_.reset();
  observer_.reset();
  signals_.fill(0.0);
}

bool AbsmcDo::set_gains(const AbsmcDoGains& gains) noexcept {
  if (!gains_within_bounds(gains) || gains.observer_substeps != gains_.observer_substeps ||
      gains.state_acquisition != gains_.state_acquisition ||
      gains.differentiator_lipschitz_m_per_s2 != gains_.differentiator_lipschitz_m_per_s2 ||
      gains.observer_bandwidth_rad_per_s != gains_.observer_bandwidth_rad_per_s) {
    return false;
  }
  gains_ = gains;
  observer_.set_gains(gains.observer());
  return true;
}

double AbsmcDo::switching(double s) const noexcept {
  const double direction = gains_.sign_function == SignFunction::kExact
                               ? sign(s)
                               : saturated_sign(s, gains_.boundary_layer_width_m_per_s2);
  return gains_.switching_gain_m_per_s3 * direction;
}

double AbsmcDo::input_gain(double sign_u, double load_pressure_Pa) const noexcept {
  return model_.input_gain_floored(sign_u, load_pressure_Pa, gains_.min_radicand_fraction);
}

Command AbsmcDo::update(const Measurement& m, const ReferenceSample& r) noexcept {
  Command command;
  command.fault = screen(m, r, range_);
  if (command.fault != Fault::kNone) return command;  // valve to null, state untouched

  const StateEstimate x = estimator_.update(m);
  if (!is_finite(x.velocity_m_per_s) || !is_finite(x.acceleration_m_per_s2)) {
    command.fault = Fault::kNonFiniteMeasurement;  // e.g. ideal mode without truth fields
    return command;
  }
  const BacksteppingErrors e = backstepping_errors(x, r, gains_.k1_per_s, gains_.k2_per_s);
  const double s = gains_.c1_per_s2 * e.e1 + gains_.c2_per_s * e.e2 + e.e3;  // eq. (18)
  observer_.prime(s);
  const double f0 = model_.drift(x.position_m, x.velocity_m_per_s, x.acceleration_m_per_s2);
  // Everything in s' that the model knows, except g0 u (eq. 20).
  const double known = gains_.c1_per_s2 * e.de1 + gains_.c2_per_s * e.de2 + f0 - e.da2;
  const double reaching = -switching(s) - gains_.k3_per_s * s;  // eq. (19)
  const double numerator = reaching - known - observer_.z2();   // g0 u, eq. (21) corrected
  const double load_pressure_Pa = m.pressure1_Pa - m.pressure2_Pa;
  const double g0 = input_gain(sign(numerator), load_pressure_Pa);
  const double unsaturated = numerator / g0;
  if (!is_finite(unsaturated) || !is_finite(observer_.z2())) {
    reset();
    command.fault = Fault::kNonFiniteComputation;
    return command;
  }
  const double limit = gains_.output_limit_V;
  command.voltage_V = clamp_symmetric(unsaturated, limit);
  command.saturated = command.voltage_V != unsaturated;

  signals_ = {e.e1, e.e2, e.e3, s, observer_.z1(), observer_.z2(), x.velocity_m_per_s,
              x.acceleration_m_per_s2, g0, unsaturated, switching(s)};

  // The observer sees the input actually applied (saturated), so it stays consistent when the
  // valve saturates.
  const double applied_gain = input_gain(sign(command.voltage_V), load_pressure_Pa);
  observer_.propagate(s, known + applied_gain * command.voltage_V);
  return command;
}

}  // namespace hydrosteer::control
