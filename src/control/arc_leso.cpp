#include "hydrosteer/control/arc_leso.hpp"

#include <Eigen/Core>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <stdexcept>

#include "hydrosteer/control/controller.hpp"
#include "hydrosteer/control/gain_validation.hpp"
#include "hydrosteer/control/signal_math.hpp"
#include "hydrosteer/model/design_model.hpp"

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

namespace {

/// Exact zero-order-hold discretisation of the spool x_v'' = w^2 (u - x_v) - 2 zeta w x_v',
/// augmented with q' = x_v so that q(T) is the integral of x_v over the period: the
/// exponential of [[A, B], [0, 0]] T (Eigen's Pade scaling and squaring, at construction).
struct Discretised {
  Eigen::Matrix4d m;
};

Discretised discretise_spool(double natural_frequency_rad_per_s, double damping_ratio,
                             double period_s) {
  const double w = natural_frequency_rad_per_s;
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();  // state (q, x_v, x_v'), input u
  a(0, 1) = 1.0;
  a(1, 2) = 1.0;
  a(2, 1) = -w * w;
  a(2, 2) = -2.0 * damping_ratio * w;
  a(2, 3) = w * w;
  return {(a * period_s).exp()};
}

}  // namespace

ArcLeso::ArcLeso(const ArcLesoGains& gains, const model::PlantParameters& nominal,
                 double control_period_s, const MeasurementRange& range)
    : gains_(gains), period_s_(control_period_s), range_(range) {
  throw_if_invalid(ArcLesoGains::kTypeName, validate(gains));
  if (!(control_period_s > 0.0) || !std::isfinite(control_period_s)) {
    throw std::invalid_argument("arc-leso: the control period must be positive and finite");
  }
  area_m2_ = nominal.cylinder.piston_area_m2;
  mass_kg_ = nominal.load.mass_kg;
  damping_N_s_per_m_ = nominal.load.viscous_damping_N_s_per_m;
  stiffness_N_per_m_ = nominal.load.stiffness_N_per_m;
  supply_pressure_Pa_ = nominal.fluid.supply_pressure_Pa - nominal.fluid.return_pressure_Pa;
  flow_gain_per_area_ = model::load_flow_gain(nominal) / area_m2_;
  if (!(flow_gain_per_area_ > 0.0) || !(supply_pressure_Pa_ > 0.0)) {
    throw std::invalid_argument("arc-leso: the nominal plant has no positive velocity gain");
  }
  const double spool_w = gains_.spool_bandwidth_rad_per_s;
  if (spool_w > 0.0) {
    const Discretised d = discretise_spool(spool_w, gains_.spool_damping_ratio, period_s_);
    spool_step_.phi = {d.m(1, 1), d.m(1, 2), d.m(2, 1), d.m(2, 2)};
    spool_step_.gamma = {d.m(1, 3), d.m(2, 3)};
    spool_step_.integral = {d.m(0, 1), d.m(0, 2)};
    spool_step_.integral_u = d.m(0, 3);
    spool_lead_s_ = 2.0 * gains_.spool_damping_ratio / spool_w;
    spool_lead_s2_ = 1.0 / (spool_w * spool_w);
  } else {
    spool_step_.gamma = {1.0, 0.0};  // x_v = u at once
    spool_step_.integral_u = period_s_;
  }
  // Current-estimator LESO on F = [[1, T], [0, 1]] (d enters y like a velocity), H = [1, 0]:
  // the error matrix F (I - l H) has characteristic polynomial z^2 - (2 - l1 - T l2) z +
  // (1 - l1); a double root at p = exp(-omega_o T) gives l1 = 1 - p^2, l2 = (1 - p)^2 / T.
  const double p = std::exp(-gains_.observer_bandwidth_rad_per_s * period_s_);
  observer_gain_position_ = 1.0 - p * p;
  observer_gain_disturbance_per_s_ = (1.0 - p) * (1.0 - p) / period_s_;
  reset();
}

void ArcLeso::reset() noexcept {
  position_estimate_m_ = 0.0;
  disturbance_estimate_m_per_s_ = 0.0;
  spool_ = {};
  gain_estimate_ = 1.0;
  last_command_V_ = 0.0;
  last_velocity_gain_ = flow_gain_per_area_ * std::sqrt(supply_pressure_Pa_);
  history_V_.fill(0.0);
  initialised_ = false;
  dropped_samples_ = 0;
  signals_.fill(0.0);
}

bool ArcLeso::set_gains(const ArcLesoGains& gains) noexcept {
  if (!gains_within_bounds(gains) || !(gains.min_gain_ratio < 1.0 && gains.max_gain_ratio > 1.0) ||
      gains.latency_periods != gains_.latency_periods ||
      gains.observer_bandwidth_rad_per_s != gains_.observer_bandwidth_rad_per_s ||
      gains.spool_bandwidth_rad_per_s != gains_.spool_bandwidth_rad_per_s ||
      gains.spool_damping_ratio != gains_.spool_damping_ratio) {
    return false;
  }
  gains_ = gains;
  gain_estimate_ = clamp_to(gain_estimate_, gains_.min_gain_ratio, gains_.max_gain_ratio);
  return true;
}

double ArcLeso::spool_integral(const Spool& x, double u) const noexcept {
  return spool_step_.integral[0] * x.position_V + spool_step_.integral[1] * x.rate_V_per_s +
         spool_step_.integral_u * u;
}

ArcLeso::Spool ArcLeso::spool_advance(const Spool& x, double u) const noexcept {
  const auto& f = spool_step_.phi;
  return {f[0] * x.position_V + f[1] * x.rate_V_per_s + spool_step_.gamma[0] * u,
          f[2] * x.position_V + f[3] * x.rate_V_per_s + spool_step_.gamma[1] * u};
}

double ArcLeso::velocity_gain(double sign_u, const ReferenceSample& r) const noexcept {
  // Desired load pressure from the reference alone (desired-trajectory regressor).
  const double desired_load_pressure_Pa =
      (mass_kg_ * r.acceleration_m_per_s2 + damping_N_s_per_m_ * r.velocity_m_per_s +
       stiffness_N_per_m_ * r.position_m) /
      area_m2_;
  const double radicand = supply_pressure_Pa_ - sign_u * desired_load_pressure_Pa;
  const double floor = gains_.min_radicand_fraction * supply_pressure_Pa_;
  return flow_gain_per_area_ * std::sqrt(radicand > floor ? radicand : floor);
}

Command ArcLeso::update(const Measurement& m, const ReferenceSample& r) noexcept {
  Command command;
  command.fault = screen(m, r, range_);
  const double period = period_s_;
  const int latency = gains_.latency_periods;
  double u = last_command_V_;
  double velocity_gain_used = last_velocity_gain_;
  if (command.fault == Fault::kNone) {
    if (!initialised_) {
      position_estimate_m_ = m.position_m;
      initialised_ = true;
    }
    // 1. Correct the LESO at the sample's instant t_k - L T.
    const double innovation = m.position_m - position_estimate_m_;
    position_estimate_m_ += observer_gain_position_ * innovation;
    disturbance_estimate_m_per_s_ += observer_gain_disturbance_per_s_ * innovation;
    // 2. Predict the position to t_k through the L commands sent since the sample.
    double predicted_m = position_estimate_m_;
    Spool spool = spool_;
    for (int j = 0; j < latency; ++j) {
      const double uj = history_V_[static_cast<std::size_t>(j)];
      const double q = spool_integral(spool, uj);
      predicted_m += gain_estimate_ * velocity_gain(sign(q), r) * q +
                     period * disturbance_estimate_m_per_s_;
      spool = spool_advance(spool, uj);
    }
    // 3. Desired velocity at the middle of the hold period and the spool-lag inversion.
    const double w = r.velocity_m_per_s + 0.5 * period * r.acceleration_m_per_s2;
    const double w_rate = r.acceleration_m_per_s2 + 0.5 * period * r.jerk_m_per_s3;
    const double feedforward = w + spool_lead_s_ * w_rate + spool_lead_s2_ * r.jerk_m_per_s3;
    const double error_m = r.position_m - predicted_m;
    const double feedback = gains_.position_gain_per_s * error_m +
                            gains_.robust_gain_m_per_s * std::tanh(error_m / gains_.robust_width_m) -
                            disturbance_estimate_m_per_s_;
    const double velocity_command = feedforward + feedback;
    velocity_gain_used = gain_estimate_ * velocity_gain(sign(velocity_command), r);
    const double unsaturated = velocity_command / velocity_gain_used;
    if (!is_finite(unsaturated)) {
      reset();
      command.fault = Fault::kNonFiniteComputation;
      return command;
    }
    u = clamp_symmetric(unsaturated, gains_.output_limit_V);
    command.saturated = u != unsaturated;
    // 4. Adaptation on the desired-trajectory regressor w, projected onto the box.
    const double w0 = gains_.adaptation_velocity_m_per_s;
    gain_estimate_ = clamp_to(gain_estimate_ + period * gains_.adaptation_rate_per_s * w *
                                                disturbance_estimate_m_per_s_ / (w0 * w0 + w * w),
                           gains_.min_gain_ratio, gains_.max_gain_ratio);
    signals_ = {error_m, position_estimate_m_, predicted_m, disturbance_estimate_m_per_s_,
                gain_estimate_, velocity_gain_used, feedforward, feedback, unsaturated, 0.0};
  } else {
    ++dropped_samples_;  // predict through: no correction, the last command held
    command.saturated = false;
  }
  signals_[9] = static_cast<double>(dropped_samples_);
  // 5. Advance the LESO and the spool model from the sample's instant by one period with the
  // command applied then (u itself when L = 0), and shift the history.
  const double applied = latency > 0 ? history_V_[0] : u;
  if (initialised_) {
    // The flow gain depends on the sign of the spool opening, so b is taken with the sign of
    // the opening's integral q over the period: b(sgn q) q is continuous through q = 0 (both
    // sides vanish), where b(sgn u) q would jump when u changes sign with the spool still open.
    // Through a bad sample (the reference may be non-finite) the gain of the last command
    // stands in for b(r).
    const double q = spool_integral(spool_, applied);
    const double gain = command.fault == Fault::kNone
                            ? gain_estimate_ * velocity_gain(sign(q), r)
                            : velocity_gain_used;
    position_estimate_m_ += gain * q + period * disturbance_estimate_m_per_s_;
    spool_ = spool_advance(spool_, applied);
  }
  for (int j = 0; j + 1 < latency; ++j) {
    history_V_[static_cast<std::size_t>(j)] = history_V_[static_cast<std::size_t>(j) + 1];
  }
  if (latency > 0) history_V_[static_cast<std::size_t>(latency) - 1] = u;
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
  s[5] = last_command_V_;
  for (std::size_t j = 0; j < history_V_.size(); ++j) s[6 + j] = history_V_[j];
  return s;
}

void ArcLeso::set_state(const std::array<double, kStateSize>& s) noexcept {
  position_estimate_m_ = s[0];
  disturbance_estimate_m_per_s_ = s[1];
  spool_ = {s[2], s[3]};
  gain_estimate_ = s[4];
  last_command_V_ = s[5];
  for (std::size_t j = 0; j < history_V_.size(); ++j) history_V_[j] = s[6 + j];
  initialised_ = true;
}

}  // namespace hydrosteer::control
