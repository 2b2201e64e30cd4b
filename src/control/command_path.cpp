#include "hydrosteer/control/command_path.hpp"

#include <Eigen/Core>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <stdexcept>

#include "hydrosteer/model/design_model.hpp"

namespace hydrosteer::control {

FlowSource::FlowSource(const model::PlantParameters& nominal, double min_radicand_fraction)
    : min_radicand_fraction_(min_radicand_fraction) {
  area_m2_ = nominal.cylinder.piston_area_m2;
  mass_kg_ = nominal.load.mass_kg;
  damping_N_s_per_m_ = nominal.load.viscous_damping_N_s_per_m;
  stiffness_N_per_m_ = nominal.load.stiffness_N_per_m;
  supply_pressure_Pa_ = nominal.fluid.supply_pressure_Pa - nominal.fluid.return_pressure_Pa;
  return_pressure_Pa_ = nominal.fluid.return_pressure_Pa;
  flow_gain_per_area_ = model::load_flow_gain(nominal) / area_m2_;
  if (!(flow_gain_per_area_ > 0.0) || !(supply_pressure_Pa_ > 0.0)) {
    throw std::invalid_argument("the nominal plant has no positive velocity gain");
  }
}

double FlowSource::desired_load_pressure(const ReferenceSample& r) const noexcept {
  return (mass_kg_ * r.acceleration_m_per_s2 + damping_N_s_per_m_ * r.velocity_m_per_s +
          stiffness_N_per_m_ * r.position_m) /
         area_m2_;
}

double FlowSource::desired_load_pressure_rate(const ReferenceSample& r) const noexcept {
  return (mass_kg_ * r.jerk_m_per_s3 + damping_N_s_per_m_ * r.acceleration_m_per_s2 +
          stiffness_N_per_m_ * r.velocity_m_per_s) /
         area_m2_;
}

double FlowSource::rest_load_pressure(double position_m) const noexcept {
  return stiffness_N_per_m_ * position_m / area_m2_;
}

double FlowSource::velocity_gain_at(double sign_u, double load_pressure_Pa) const noexcept {
  return velocity_gain_at(sign_u, load_pressure_Pa, supply_pressure_Pa_);
}

double FlowSource::velocity_gain_at(double sign_u, double load_pressure_Pa,
                                    double supply_pressure_Pa) const noexcept {
  const double radicand = supply_pressure_Pa - sign_u * load_pressure_Pa;
  const double floor = min_radicand_fraction_ * supply_pressure_Pa;
  return flow_gain_per_area_ * std::sqrt(radicand > floor ? radicand : floor);
}

double FlowSource::velocity_gain(double sign_u, const ReferenceSample& r) const noexcept {
  // Desired load pressure from the reference alone (desired-trajectory regressor).
  return velocity_gain_at(sign_u, desired_load_pressure(r));
}

double FlowSource::nominal_gain() const noexcept {
  return flow_gain_per_area_ * std::sqrt(supply_pressure_Pa_);
}

CommandPath::CommandPath(const CommandPathSettings& settings, double control_period_s)
    : settings_(settings), period_s_(control_period_s) {
  if (!(control_period_s > 0.0) || !std::isfinite(control_period_s)) {
    throw std::invalid_argument("the control period must be positive and finite");
  }
  if (!(settings.actuator_latency_s >= 0.0) || !std::isfinite(settings.actuator_latency_s) ||
      settings.sample_age_periods < 0) {
    throw std::invalid_argument("a latency must be finite and >= 0");
  }
  // D_a = (m + phi) T, a phi within 1e-9 of a whole number snapped to it (as sim::split_delay).
  const double periods = settings.actuator_latency_s / control_period_s;
  const double nearest = std::round(periods);
  int whole_actuator = static_cast<int>(std::floor(periods));
  double fraction = periods - std::floor(periods);
  if (std::abs(periods - nearest) <= 1.0e-9) {
    whole_actuator = static_cast<int>(nearest);
    fraction = 0.0;
  }
  if (!(periods < kMaxHistory) || settings.sample_age_periods + whole_actuator > kMaxHistory - 1) {
    throw std::invalid_argument("the latency exceeds the command history (" +
                                std::to_string(kMaxHistory - 1) + " periods)");
  }
  whole_ = settings.sample_age_periods + whole_actuator;
  head_s_ = fraction * control_period_s;
  full_ = discretise(control_period_s);
  if (head_s_ > 0.0) {
    head_ = discretise(head_s_);
    tail_ = discretise(control_period_s - head_s_);
  }
  reset();
}

CommandPath::Segment CommandPath::discretise(double duration_s) const {
  Segment s;
  s.duration_s = duration_s;
  const double w = settings_.spool_bandwidth_rad_per_s;
  if (!(w > 0.0)) {
    s.gamma = {1.0, 0.0};  // x_v = u at once
    s.integral_u = duration_s;
    return s;
  }
  // Exact zero-order hold of x_v'' = w^2 (u - x_v) - 2 zeta w x_v', augmented with q' = x_v so
  // that q(duration) is the integral of x_v: the exponential of [[A, B], [0, 0]] duration.
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();  // state (q, x_v, x_v'), input u
  a(0, 1) = 1.0;
  a(1, 2) = 1.0;
  a(2, 1) = -w * w;
  a(2, 2) = -2.0 * settings_.spool_damping_ratio * w;
  a(2, 3) = w * w;
  const Eigen::Matrix4d m = (a * duration_s).exp();
  s.phi = {m(1, 1), m(1, 2), m(2, 1), m(2, 2)};
  s.gamma = {m(1, 3), m(2, 3)};
  s.integral = {m(0, 1), m(0, 2)};
  s.integral_u = m(0, 3);
  return s;
}

CommandPath::Motion CommandPath::advance(const Segment& s, const Spool& x,
                                         double u) const noexcept {
  Motion out;
  out.integral_V_s =
      s.integral[0] * x.position_V + s.integral[1] * x.rate_V_per_s + s.integral_u * u;
  const auto& f = s.phi;
  out.end = {f[0] * x.position_V + f[1] * x.rate_V_per_s + s.gamma[0] * u,
             f[2] * x.position_V + f[3] * x.rate_V_per_s + s.gamma[1] * u};
  out.change_V = out.end.position_V - x.position_V;
  return out;
}

CommandPath::Motion CommandPath::period(const Spool& x, double before_V,
                                        double after_V) const noexcept {
  if (!(head_s_ > 0.0)) return advance(full_, x, after_V);
  const Motion first = advance(head_, x, before_V);
  Motion second = advance(tail_, first.end, after_V);
  second.integral_V_s += first.integral_V_s;
  second.change_V = second.end.position_V - x.position_V;
  return second;
}

CommandPath::Motion CommandPath::head(const Spool& x, double u_V) const noexcept {
  if (!(head_s_ > 0.0)) return Motion{x, 0.0, 0.0};
  return advance(head_, x, u_V);
}

void CommandPath::push(double u_V) noexcept {
  for (std::size_t i = history_.size() - 1; i > 0; --i) history_[i] = history_[i - 1];
  history_[0] = u_V;
}

void CommandPath::reset() noexcept { history_.fill(0.0); }

ReferenceSample preview(const ReferenceSample& r, double lead_s) noexcept {
  if (lead_s == 0.0) return r;
  const double d = lead_s;
  ReferenceSample out = r;
  out.position_m =
      r.position_m +
      d * (r.velocity_m_per_s + d * (0.5 * r.acceleration_m_per_s2 + d * r.jerk_m_per_s3 / 6.0));
  out.velocity_m_per_s =
      r.velocity_m_per_s + d * (r.acceleration_m_per_s2 + 0.5 * d * r.jerk_m_per_s3);
  out.acceleration_m_per_s2 = r.acceleration_m_per_s2 + d * r.jerk_m_per_s3;
  return out;
}

}  // namespace hydrosteer::control
