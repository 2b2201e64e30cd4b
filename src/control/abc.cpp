#include "hydrosteer/control/abc.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hydrosteer/control/backstepping_errors.hpp"
#include "hydrosteer/control/controller.hpp"
#include "hydrosteer/control/gain_validation.hpp"
#include "hydrosteer/control/signal_math.hpp"

namespace hydrosteer::control {

static_assert(ControllerLike<Abc>);

namespace {

/// Box [r theta_n, theta_n / r] for a nominal value of either sign (r >= 1).
ProjectionBox ratio_box(double nominal, double ratio) noexcept {
  const double a = nominal * ratio;
  const double b = nominal / ratio;
  return a < b ? ProjectionBox{a, b} : ProjectionBox{b, a};
}

}  // namespace

std::vector<FieldError> validate(const AbcGains& gains) {
  std::vector<FieldError> errors = bound_errors(gains);
  if (gains.max_input_gain_ratio < gains.min_input_gain_ratio) {
    errors.push_back({"max_input_gain_ratio", gains.max_input_gain_ratio,
                      "max_input_gain_ratio must be >= min_input_gain_ratio"});
  } else if (gains.min_input_gain_ratio > 1.0) {
    errors.push_back({"min_input_gain_ratio", gains.min_input_gain_ratio,
                      "min_input_gain_ratio must be <= 1: [min_input_gain_ratio, "
                      "max_input_gain_ratio] must contain 1 (the nominal input gain)"});
  } else if (gains.max_input_gain_ratio < 1.0) {
    errors.push_back({"max_input_gain_ratio", gains.max_input_gain_ratio,
                      "max_input_gain_ratio must be >= 1: [min_input_gain_ratio, "
                      "max_input_gain_ratio] must contain 1 (the nominal input gain)"});
  }
  return errors;
}

Abc::Abc(const AbcGains& gains, const model::PlantParameters& nominal, double control_period_s,
         const MeasurementRange& range)
    : gains_(gains), core_(gains, nominal, control_period_s, range) {
  throw_if_invalid(AbcGains::kTypeName, validate(gains));
  core_.require_invertible_design_model(AbcGains::kTypeName);
  const model::DesignModel& model = core_.design_model();
  theta2_box_ = ratio_box(model.theta2_per_s2, gains.parameter_bound_ratio);
  theta3_box_ = ratio_box(model.theta3_per_s, gains.parameter_bound_ratio);
  disturbance_box_ = {-gains.max_abs_disturbance_m_per_s3, gains.max_abs_disturbance_m_per_s3};
  input_gain_box_ = {gains.min_input_gain_ratio, gains.max_input_gain_ratio};
  reset();
}

Abc::Estimates Abc::nominal_estimates() const noexcept {
  return {core_.design_model().theta2_per_s2, core_.design_model().theta3_per_s, 0.0, 1.0};
}

void Abc::reset() noexcept {
  restart();
  core_.reset_dropped_samples();
}

void Abc::restart() noexcept {
  core_.reset();
  estimates_ = nominal_estimates();
  signals_.fill(0.0);
}

bool Abc::set_gains(const AbcGains& gains) noexcept {
  if (!gains_within_bounds(gains) || !BacksteppingCore::same_estimator(gains_, gains) ||
      gains.parameter_bound_ratio != gains_.parameter_bound_ratio ||
      gains.max_abs_disturbance_m_per_s3 != gains_.max_abs_disturbance_m_per_s3 ||
      gains.min_input_gain_ratio != gains_.min_input_gain_ratio ||
      gains.max_input_gain_ratio != gains_.max_input_gain_ratio) {
    return false;
  }
  gains_ = gains;
  return true;
}

std::array<double, Abc::kStateSize> Abc::state() const noexcept {
  std::array<double, kStateSize> x{};
  const auto estimator = core_.estimator_state();
  std::copy(estimator.begin(), estimator.end(), x.begin());
  const std::size_t n = estimator.size();
  x[n] = estimates_.theta2_per_s2;
  x[n + 1] = estimates_.theta3_per_s;
  x[n + 2] = estimates_.disturbance_m_per_s3;
  x[n + 3] = estimates_.input_gain_ratio;
  core_.read_predictor_state(std::span<double>(x).subspan(n + 4));
  return x;
}

void Abc::set_state(const std::array<double, kStateSize>& x) noexcept {
  std::array<double, StateEstimator::kStateSize> estimator{};
  std::copy(x.begin(), x.begin() + estimator.size(), estimator.begin());
  core_.set_estimator_state(estimator);
  const std::size_t n = estimator.size();
  estimates_ = {x[n], x[n + 1], x[n + 2], x[n + 3]};
  core_.write_predictor_state(std::span<const double>(x).subspan(n + 4));
}

double Abc::nominal_gain(double sign_u, double load_pressure_Pa) const noexcept {
  return core_.input_gain(sign_u, load_pressure_Pa, gains_.min_radicand_fraction);
}

Command Abc::update(const Measurement& m, const ReferenceSample& r) noexcept {
  Measurement seen = m;
  ReferenceSample aim = r;
  core_.predict(seen, aim);
  const Command command = update_law(seen, aim);
  core_.record(command.voltage_V, r);
  return command;
}

Command Abc::update_law(const Measurement& m, const ReferenceSample& r) noexcept {
  Command command;
  const BacksteppingCore::Opening opening = core_.open(m, r, gains_);
  // A dropped sample: the estimator predicted through it; the estimates are frozen (no e3 to
  // adapt on) and the last command is held.
  if (opening.fault != Fault::kNone) return core_.held(opening.fault);
  const StateEstimate& x = opening.x;
  const BacksteppingErrors& e = opening.e;
  const double load_pressure_Pa = opening.load_pressure_Pa;
  const model::DesignModel& model = core_.design_model();
  Estimates& th = estimates_;
  // Regressors of theta2^, theta3^ (and below of b^): on the estimated state (the default) or
  // on the reference (desired-trajectory regressors). The remainder x - phi is compensated
  // with the nominal theta_n, so at theta^ = theta_n both give the same law.
  const bool on_reference = gains_.adaptation_regressor == AdaptationRegressor::kReference;
  const double phi2 = on_reference ? r.velocity_m_per_s : x.velocity_m_per_s;
  const double phi3 = on_reference ? r.acceleration_m_per_s2 : x.acceleration_m_per_s2;
  const double model_term = model.theta1_per_s3 * x.position_m + th.theta2_per_s2 * phi2 +
                            model.theta2_per_s2 * (x.velocity_m_per_s - phi2) +
                            th.theta3_per_s * phi3 +
                            model.theta3_per_s * (x.acceleration_m_per_s2 - phi3) +
                            th.disturbance_m_per_s3;
  // Desired b^ w (step 3).
  const double desired = -gains_.k3_per_s * e.e3 - e.e2 + e.da2 - model_term;
  const double gain = th.input_gain_ratio * nominal_gain(sign(desired), load_pressure_Pa);
  const double unsaturated = desired / gain;
  if (!is_finite(unsaturated)) {
    restart();
    command.fault = Fault::kNonFiniteComputation;
    return command;
  }
  command.voltage_V = clamp_symmetric(unsaturated, gains_.output_limit_V);
  command.saturated = command.voltage_V != unsaturated;
  core_.remember(command);

  signals_ = {e.e1, e.e2, e.e3, th.theta2_per_s2, th.theta3_per_s, th.disturbance_m_per_s3,
              th.input_gain_ratio, x.velocity_m_per_s, x.acceleration_m_per_s2, gain, unsaturated};

  // Adaptation (Lyapunov step 3), made robust (Ioannou & Sun, ch. 8): on the dead-zoned e3
  // (delta = 0 by default) and with the sigma-modification -sigma (theta^ - theta_n). e3 and
  // the state regressors share the sensor noise, so e3 phi has a non-zero mean even at the true
  // parameters; integrated, that mean was a drift, with the leakage it is a bounded offset.
  const double e3 = dead_zone(e.e3, gains_.adaptation_dead_zone_m_per_s2);
  // b's regressor: the applied input w, or on the reference the nominal input the reference
  // needs, w_d = yd''' - theta1 yd - theta2_n yd' - theta3_n yd'' (m/s^3).
  const double w =
      on_reference ? r.jerk_m_per_s3 - model.theta1_per_s3 * r.position_m -
                         model.theta2_per_s2 * r.velocity_m_per_s -
                         model.theta3_per_s * r.acceleration_m_per_s2
                   : nominal_gain(sign(command.voltage_V), load_pressure_Pa) * command.voltage_V;
  const double T = core_.period_s();
  const double sigma = gains_.adaptation_leakage_per_s;
  const Estimates nominal = nominal_estimates();
  // One explicit Euler step of theta^' = Proj(gradient - sigma (theta^ - theta_n)).
  const auto adapt = [&](double estimate, double nominal_value, double gradient,
                         const ProjectionBox& box) noexcept {
    return projected_step(estimate, gradient - sigma * (estimate - nominal_value), T, box);
  };
  th.theta2_per_s2 = adapt(th.theta2_per_s2, nominal.theta2_per_s2,
                           gains_.theta2_adaptation_per_m2 * e3 * phi2, theta2_box_);
  th.theta3_per_s = adapt(th.theta3_per_s, nominal.theta3_per_s,
                          gains_.theta3_adaptation_s2_per_m2 * e3 * phi3, theta3_box_);
  th.disturbance_m_per_s3 = adapt(th.disturbance_m_per_s3, nominal.disturbance_m_per_s3,
                                  gains_.disturbance_adaptation_per_s2 * e3, disturbance_box_);
  th.input_gain_ratio = adapt(th.input_gain_ratio, nominal.input_gain_ratio,
                              gains_.input_gain_adaptation_s4_per_m2 * e3 * w, input_gain_box_);
  return command;
}

}  // namespace hydrosteer::control
