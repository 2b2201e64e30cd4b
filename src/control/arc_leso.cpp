#include "hydrosteer/control/arc_leso.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "hydrosteer/control/controller.hpp"
#include "hydrosteer/control/gain_validation.hpp"
#include "hydrosteer/control/signal_math.hpp"
#include "hydrosteer/model/cylinder.hpp"

namespace hydrosteer::control {

static_assert(ControllerLike<ArcLeso>);

std::vector<FieldError> validate(const ArcLesoGains& gains) {
  std::vector<FieldError> errors = bound_errors(gains);
  if (errors.empty() && !(gains.min_gain_ratio < 1.0 && gains.max_gain_ratio > 1.0)) {
    errors.push_back({"min_gain_ratio", gains.min_gain_ratio,
                      "the projection box [min_gain_ratio, max_gain_ratio] must contain the "
                      "nominal 1 strictly inside"});
  }
  return errors;
}

std::vector<FieldError> validate(const ArcLesoGains& gains, double control_period_s) {
  std::vector<FieldError> errors = validate(gains);
  if (errors.empty() && control_period_s > 0.0) {
    const double periods = gains.latency_periods + gains.actuator_latency_s / control_period_s;
    if (!(periods < CommandPath::kMaxHistory - 1 + 1.0e-9)) {
      errors.push_back({"actuator_latency_s", gains.actuator_latency_s,
                        fmt::format("latency_periods + actuator_latency_s / T = {:g} periods at "
                                    "T = {:g} s; the command history holds {}",
                                    periods, control_period_s, CommandPath::kMaxHistory - 1)});
    }
  }
  return errors;
}

namespace {

CommandPathSettings path_settings(const ArcLesoGains& g) {
  return {g.spool_bandwidth_rad_per_s, g.spool_damping_ratio, g.latency_periods,
          g.actuator_latency_s};
}

}  // namespace

ArcLeso::ArcLeso(const ArcLesoGains& gains, const model::PlantParameters& nominal,
                 double control_period_s, const MeasurementRange& range)
    : gains_(gains),
      period_s_(control_period_s),
      range_(range),
      flow_((throw_if_invalid(ArcLesoGains::kTypeName, validate(gains, control_period_s)), nominal),
            gains.min_radicand_fraction),
      path_(path_settings(gains), control_period_s) {
  const double spool_w = gains_.spool_bandwidth_rad_per_s;
  if (spool_w > 0.0) {
    spool_lead_s_ = 2.0 * gains_.spool_damping_ratio / spool_w;
    spool_lead_s2_ = 1.0 / (spool_w * spool_w);
  }
  // Current-estimator LESO on F = [[1, T], [0, 1]] (d enters y like a velocity), H = [1, 0]:
  // the error matrix F (I - l H) has characteristic polynomial z^2 - (2 - l1 - T l2) z +
  // (1 - l1); roots p1, p2 give l1 = 1 - p1 p2 and l2 = (1 - p1)(1 - p2) / T. With the pole
  // ratio rho they sit at exp(-omega_o rho T) and exp(-omega_o T / rho) (rho = 1: the double
  // root p = exp(-omega_o T), l1 = 1 - p^2, l2 = (1 - p)^2 / T).
  cylinder_ = nominal.cylinder;
  initial_friction_N_ = nominal.load.coulomb_friction_N;
  bulk_modulus_Pa_ = nominal.fluid.bulk_modulus_Pa;
  set_filter_coefficients();
  reset();
}

void ArcLeso::set_observer_gains(double factor) noexcept {
  observer_factor_ = factor;
  const double omega_T = factor * gains_.observer_bandwidth_rad_per_s * period_s_;
  const double fast_pole = std::exp(-omega_T * gains_.observer_pole_ratio);
  const double slow_pole = std::exp(-omega_T / gains_.observer_pole_ratio);
  observer_gain_position_ = 1.0 - fast_pole * slow_pole;
  observer_gain_disturbance_per_s_ = (1.0 - fast_pole) * (1.0 - slow_pole) / period_s_;
}

double ArcLeso::acquisition_factor() const noexcept {
  const double a = gains_.acquisition_gain_ratio;
  if (!(a > 1.0)) return 1.0;
  const double x =
      static_cast<double>(periods_since_start_) * period_s_ / gains_.acquisition_time_s;
  if (!(x < 1.0)) return 1.0;
  const double smoothstep = x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
  return a + (1.0 - a) * smoothstep;
}

void ArcLeso::set_filter_coefficients() noexcept {
  pressure_alpha_ = 1.0 - std::exp(-gains_.pressure_rate_bandwidth_rad_per_s * period_s_);
  offset_alpha_ = 1.0 - std::exp(-gains_.pressure_offset_bandwidth_rad_per_s * period_s_);
  supply_alpha_ = 1.0 - std::exp(-gains_.supply_estimate_bandwidth_rad_per_s * period_s_);
  friction_alpha_ = 1.0 - std::exp(-gains_.friction_adaptation_bandwidth_rad_per_s * period_s_);
}

void ArcLeso::reset() noexcept {
  filtered_load_pressure_Pa_ = 0.0;
  pressure_offset_Pa_ = 0.0;
  supply_estimate_Pa_ = flow_.supply_pressure();
  friction_estimate_N_ = initial_friction_N_;
  pressure_primed_ = false;
  load_pressure_Pa_ = 0.0;
  position_estimate_m_ = 0.0;
  disturbance_estimate_m_per_s_ = 0.0;
  spool_ = {};
  gain_estimate_ = 1.0;
  extra_lag_s_ = 0.0;
  last_command_V_ = 0.0;
  last_velocity_gain_ = flow_.nominal_gain();
  path_.reset();
  initialised_ = false;
  periods_since_start_ = 0;
  set_observer_gains(acquisition_factor());
  dropped_samples_ = 0;
  signals_.fill(0.0);
}

bool ArcLeso::set_gains(const ArcLesoGains& gains) noexcept {
  if (!gains_within_bounds(gains) || !(gains.min_gain_ratio < 1.0 && gains.max_gain_ratio > 1.0) ||
      gains.latency_periods != gains_.latency_periods ||
      gains.actuator_latency_s != gains_.actuator_latency_s ||
      gains.observer_bandwidth_rad_per_s != gains_.observer_bandwidth_rad_per_s ||
      gains.observer_pole_ratio != gains_.observer_pole_ratio ||
      gains.spool_bandwidth_rad_per_s != gains_.spool_bandwidth_rad_per_s ||
      gains.spool_damping_ratio != gains_.spool_damping_ratio ||
      gains.min_radicand_fraction != gains_.min_radicand_fraction) {
    return false;
  }
  gains_ = gains;
  set_filter_coefficients();
  if (offset_alpha_ == 0.0) pressure_offset_Pa_ = 0.0;
  if (supply_alpha_ == 0.0) supply_estimate_Pa_ = flow_.supply_pressure();
  if (friction_alpha_ == 0.0) friction_estimate_N_ = initial_friction_N_;
  gain_estimate_ = clamp_to(gain_estimate_, gains_.min_gain_ratio, gains_.max_gain_ratio);
  extra_lag_s_ = clamp_to(extra_lag_s_, gains_.min_extra_lag_s, gains_.max_extra_lag_s);
  return true;
}

double ArcLeso::displacement(const CommandPath::Motion& motion, double duration_s,
                             const ReferenceSample& r) const noexcept {
  // The flow gain depends on the sign of the spool opening, so b is taken with the sign of
  // the opening's integral over the stretch: b(sgn q) q is continuous through q = 0 (both
  // sides vanish), where b(sgn u) q would jump when u changes sign with the spool still open.
  const double q = motion.integral_V_s - extra_lag_s_ * motion.change_V;
  return gain_estimate_ * gain_at(sign(q), r) * q + duration_s * disturbance_estimate_m_per_s_;
}

double ArcLeso::gain_at(double sign_q, const ReferenceSample& r) const noexcept {
  const double w = gains_.measured_pressure_weight;
  return flow_.velocity_gain_at(
      sign_q, w * filtered_load_pressure_Pa_ + (1.0 - w) * flow_.desired_load_pressure(r),
      supply_estimate_Pa_);
}

double ArcLeso::friction_regressor(const ReferenceSample& r) const noexcept {
  if (friction_alpha_ == 0.0) return 0.0;
  return std::tanh(r.velocity_m_per_s / gains_.friction_smoothing_velocity_m_per_s);
}

double ArcLeso::desired_pressure_rate(const ReferenceSample& r) const noexcept {
  double rate = flow_.desired_load_pressure_rate(r);
  if (friction_alpha_ > 0.0) {
    // d/dt of F^ s(r') / A, with s' = (1 - s^2) r'' / v_f.
    const double s = friction_regressor(r);
    rate += friction_estimate_N_ * (1.0 - s * s) * r.acceleration_m_per_s2 /
            (gains_.friction_smoothing_velocity_m_per_s * flow_.piston_area());
  }
  return rate;
}

double ArcLeso::compliance(double position_m) const noexcept {
  const double half = 0.5 * cylinder_.stroke_m;
  const double y = position_m > half ? half : (position_m < -half ? -half : position_m);
  const model::cylinder::ChamberVolumes v = model::cylinder::chamber_volumes(y, cylinder_);
  return v.chamber1_m3 * v.chamber2_m3 /
         (cylinder_.piston_area_m2 * bulk_modulus_Pa_ * (v.chamber1_m3 + v.chamber2_m3));
}

Command ArcLeso::update(const Measurement& m, const ReferenceSample& r) noexcept {
  Command command;
  command.fault = screen(m, r, range_);
  const double period = period_s_;
  double u = last_command_V_;
  double velocity_gain_used = last_velocity_gain_;
  if (command.fault == Fault::kNone) {
    // The transducers' offset b^ (R6): the slow part of what the measured load pressure has
    // beyond the design model's p_Ld(r) (a constant load would land here too: the flow gain
    // then sees it as the law with w = 0 does, and d^ takes it). The first sample primes it
    // with what the load at rest would not explain (k_s y / A): a loop starts at rest, where
    // p_Ld(r) of a moving reference is not yet the load pressure. With the friction model
    // (R8), b^ and F^ are one least-mean-squares fit of the residual to the regressors 1 and s.
    const double raw_load_pressure = m.pressure1_Pa - m.pressure2_Pa;
    if (offset_alpha_ > 0.0 || friction_alpha_ > 0.0) {
      if (!pressure_primed_ && offset_alpha_ > 0.0) {
        pressure_offset_Pa_ = raw_load_pressure - flow_.rest_load_pressure(m.position_m);
      } else {
        const double s = friction_regressor(r);
        const double residual = raw_load_pressure - flow_.desired_load_pressure(r) -
                                pressure_offset_Pa_ -
                                friction_estimate_N_ * s / flow_.piston_area();
        pressure_offset_Pa_ += offset_alpha_ * residual;
        if (friction_alpha_ > 0.0) {
          const double next =
              friction_estimate_N_ + friction_alpha_ * s * flow_.piston_area() * residual;
          friction_estimate_N_ = next > 0.0 ? next : 0.0;
        }
      }
    }
    if (supply_alpha_ > 0.0) {
      const double supply = m.pressure1_Pa + m.pressure2_Pa - 2.0 * flow_.return_pressure();
      supply_estimate_Pa_ =
          pressure_primed_ ? supply_estimate_Pa_ + supply_alpha_ * (supply - supply_estimate_Pa_)
                           : supply;
    }
    const double measured_load_pressure = raw_load_pressure - pressure_offset_Pa_;
    const double deflection_m =
        gains_.compliance_gain > 0.0
            ? gains_.compliance_gain * compliance(m.position_m) * measured_load_pressure
            : 0.0;
    double pressure_rate = 0.0;
    if (!pressure_primed_) {
      filtered_load_pressure_Pa_ = measured_load_pressure;
      pressure_primed_ = true;
    } else if (pressure_alpha_ > 0.0) {
      const double before = filtered_load_pressure_Pa_;
      filtered_load_pressure_Pa_ += pressure_alpha_ * (measured_load_pressure - before);
      pressure_rate = (filtered_load_pressure_Pa_ - before) / period;
    } else {
      filtered_load_pressure_Pa_ = measured_load_pressure;  // no filter: the flow gain's as read
    }
    load_pressure_Pa_ = measured_load_pressure;
    const double flow_position_m = m.position_m + deflection_m;
    if (!initialised_) {
      position_estimate_m_ = flow_position_m;
      initialised_ = true;
    }
    // 0. The acquisition phase (R11): g k_p, g omega_o and g times the adaptation rates, the
    // observer's l1 and l2 recomputed while g moves (two exponentials, bounded time).
    const double acquisition = acquisition_factor();
    if (acquisition != observer_factor_) set_observer_gains(acquisition);
    // 1. Correct the LESO at the sample's instant t_k - L T.
    const double innovation = flow_position_m - position_estimate_m_;
    position_estimate_m_ += observer_gain_position_ * innovation;
    disturbance_estimate_m_per_s_ += observer_gain_disturbance_per_s_ * innovation;
    // 2. Predict the position to t_k + D_a, when the command of t_k reaches the valve,
    // through the commands sent since the sample (L + m whole periods and a head of phi T).
    double predicted_m = position_estimate_m_;
    Spool spool = spool_;
    for (int p = 0; p < path_.whole_periods(); ++p) {
      const CommandPath::Motion motion =
          path_.period(spool, path_.before_voltage(p, u), path_.after_voltage(p, u));
      predicted_m += displacement(motion, period, r);
      spool = motion.end;
    }
    if (path_.head_s() > 0.0) {
      const CommandPath::Motion motion =
          path_.head(spool, path_.before_voltage(path_.whole_periods(), u));
      predicted_m += displacement(motion, path_.head_s(), r);
    }
    // 3. The reference where the command acts: the error at t_k + D_a, the desired velocity
    // at the middle of the period the valve holds the command (D_a + T/2 ahead), and the
    // inversion of the model lag on the reference's own derivatives.
    const double lead = path_.preview_s();
    const ReferenceSample target = preview(r, lead);
    const ReferenceSample mid = preview(r, lead + 0.5 * period);
    const double w = mid.velocity_m_per_s;
    const double w_rate = mid.acceleration_m_per_s2;
    const double lag = spool_lead_s_ + extra_lag_s_;
    const double lag2 = spool_lead_s2_ + extra_lag_s_ * (spool_lead_s_ + extra_lag_s_);
    const double feedforward = w + lag * w_rate + lag2 * r.jerk_m_per_s3;
    const double error_m = target.position_m - (predicted_m - deflection_m);
    const double feedback =
        acquisition * gains_.position_gain_per_s * error_m +
        gains_.robust_gain_m_per_s * std::tanh(error_m / gains_.robust_width_m) -
        disturbance_estimate_m_per_s_;
    const double anticipated_rate =
        gains_.anticipated_pressure_rate_weight > 0.0
            ? gains_.anticipated_pressure_rate_weight *
                  (desired_pressure_rate(preview(r, lead + 0.5 * period + lag)) -
                   desired_pressure_rate(r))
            : 0.0;
    const double compliance_rate =
        gains_.compliance_gain * compliance(m.position_m) * (pressure_rate + anticipated_rate);
    const double velocity_command = feedforward + feedback + compliance_rate;
    velocity_gain_used = gain_estimate_ * gain_at(sign(velocity_command), target);
    const double unsaturated = velocity_command / velocity_gain_used;
    if (!is_finite(unsaturated)) {
      reset();
      command.fault = Fault::kNonFiniteComputation;
      return command;
    }
    u = clamp_symmetric(unsaturated, gains_.output_limit_V);
    command.saturated = u != unsaturated;
    // 4. Adaptation on the desired-trajectory regressors w and w', projected onto the boxes.
    const double w0 = gains_.adaptation_velocity_m_per_s;
    gain_estimate_ =
        clamp_to(gain_estimate_ + period * acquisition * gains_.adaptation_rate_per_s * w *
                                      disturbance_estimate_m_per_s_ / (w0 * w0 + w * w),
                 gains_.min_gain_ratio, gains_.max_gain_ratio);
    if (gains_.lag_adaptation_rate_per_s > 0.0) {
      const double a0 = gains_.lag_adaptation_acceleration_m_per_s2;
      extra_lag_s_ =
          clamp_to(extra_lag_s_ - period * acquisition * gains_.lag_adaptation_rate_per_s * w_rate *
                                      disturbance_estimate_m_per_s_ / (a0 * a0 + w_rate * w_rate),
                   gains_.min_extra_lag_s, gains_.max_extra_lag_s);
    }
    signals_ = {error_m,
                position_estimate_m_,
                predicted_m,
                disturbance_estimate_m_per_s_,
                gain_estimate_,
                velocity_gain_used,
                feedforward,
                feedback,
                unsaturated,
                0.0,
                extra_lag_s_,
                pressure_offset_Pa_,
                supply_estimate_Pa_,
                friction_estimate_N_};
  } else {
    ++dropped_samples_;  // predict through: no correction, the last command held
    command.saturated = false;
  }
  signals_[9] = static_cast<double>(dropped_samples_);
  // 5. Advance the LESO and the spool model from the sample's instant by one period with the
  // valve voltage of that period (u itself when there is no latency), and shift the history.
  if (initialised_) {
    const CommandPath::Motion motion =
        path_.period(spool_, path_.before_voltage(0, u), path_.after_voltage(0, u));
    if (command.fault == Fault::kNone) {
      position_estimate_m_ += displacement(motion, period, r);
    } else {
      // Through a bad sample (the reference may be non-finite) the gain of the last command
      // stands in for b(r).
      const double q = motion.integral_V_s - extra_lag_s_ * motion.change_V;
      position_estimate_m_ += velocity_gain_used * q + period * disturbance_estimate_m_per_s_;
    }
    spool_ = motion.end;
    ++periods_since_start_;
  }
  path_.push(u);
  last_command_V_ = u;
  last_velocity_gain_ = velocity_gain_used;
  command.voltage_V = u;
  return command;
}

std::array<double, ArcLeso::kStateSize> ArcLeso::state() const noexcept {
  std::array<double, kStateSize> s{};
  s[0] = position_estimate_m_;
  s[1] = disturbance_estimate_m_per_s_;
  s[2] = spool_.position_V;
  s[3] = spool_.rate_V_per_s;
  s[4] = gain_estimate_;
  s[5] = extra_lag_s_;
  s[6] = last_command_V_;
  s[7] = filtered_load_pressure_Pa_;
  s[8] = pressure_offset_Pa_;
  s[9] = supply_estimate_Pa_;
  s[10] = friction_estimate_N_;
  const auto& h = path_.history();
  for (std::size_t j = 0; j < h.size(); ++j) s[11 + j] = h[j];
  return s;
}

void ArcLeso::set_state(const std::array<double, kStateSize>& s) noexcept {
  position_estimate_m_ = s[0];
  disturbance_estimate_m_per_s_ = s[1];
  spool_ = {s[2], s[3]};
  gain_estimate_ = s[4];
  extra_lag_s_ = s[5];
  last_command_V_ = s[6];
  filtered_load_pressure_Pa_ = s[7];
  pressure_offset_Pa_ = s[8];
  supply_estimate_Pa_ = s[9];
  friction_estimate_N_ = s[10];
  pressure_primed_ = true;
  std::array<double, CommandPath::kMaxHistory> h{};
  for (std::size_t j = 0; j < h.size(); ++j) h[j] = s[11 + j];
  path_.set_history(h);
  initialised_ = true;
  // A restored loop has finished its acquisition phase (the frozen-map analysis linearises the
  // tracking loop).
  periods_since_start_ = std::numeric_limits<std::int64_t>::max() / 2;
  set_observer_gains(1.0);
}

}  // namespace hydrosteer::control
