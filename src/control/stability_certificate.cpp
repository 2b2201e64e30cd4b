#include "hydrosteer/control/stability_certificate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hydrosteer::control {

Eigen::Matrix3d lyapunov_matrix(const AbsmcDoGains& g) noexcept {
  const double k1 = g.k1_per_s, k2 = g.k2_per_s, k3 = g.k3_per_s;
  const double c1 = g.c1_per_s2, c2 = g.c2_per_s;
  Eigen::Matrix3d q;
  // -k3 s^2 expands into k3 (c1 e1 + c2 e2 + e3)^2; the cross term e2 e3 of V2' gives -1/2.
  q << k1 + k3 * c1 * c1, k3 * c1 * c2, k3 * c1,
       k3 * c1 * c2, k2 + k3 * c2 * c2, k3 * c2 - 0.5,
       k3 * c1, k3 * c2 - 0.5, k3;
  return q;
}

double condition30(const AbsmcDoGains& g) noexcept {
  const double k1 = g.k1_per_s, k2 = g.k2_per_s, k3 = g.k3_per_s;
  return k1 * k2 * k3 + k1 * k3 * g.c2_per_s - (k1 + k3 * g.c1_per_s2 * g.c1_per_s2) / 4.0;
}

ObserverErrorBound observer_error_bound(const AbsmcDoGains& g, double rho) noexcept {
  ObserverErrorBound bound;
  bound.disturbance_rate_bound_m_per_s4 = rho;
  const double a = g.fal_exponent, delta = g.fal_linear_width_m_per_s2;
  const double linear_slope = std::pow(delta, a - 1.0);  // fal(e) = e / delta^(1-a)
  const double linear_error = rho / (g.beta2 * linear_slope);
  bound.in_linear_zone = linear_error <= delta;
  bound.sliding_error_m_per_s2 =
      bound.in_linear_zone ? linear_error : std::pow(rho / g.beta2, 1.0 / a);
  bound.disturbance_error_m_per_s3 = g.beta1_per_s * bound.sliding_error_m_per_s2;
  bound.switching_gain_sufficient =
      g.switching_gain_m_per_s3 > bound.disturbance_error_m_per_s3;
  // Invert: |z2 - D| = eps  <=>  |z1 - s| = eps / beta1.
  const double covered_error = g.switching_gain_m_per_s3 / g.beta1_per_s;
  bound.max_covered_disturbance_rate_m_per_s4 =
      covered_error <= delta ? covered_error * g.beta2 * linear_slope
                             : g.beta2 * std::pow(covered_error, a);
  return bound;
}

double impulse_response_l1_norm(const Eigen::Matrix2d& a, const Eigen::Vector2d& b,
                                const Eigen::RowVector2d& c) {
  const Eigen::EigenSolver<Eigen::Matrix2d> solver(a, false);
  const Eigen::Vector2cd lambda = solver.eigenvalues();
  const double slowest = std::min(-lambda[0].real(), -lambda[1].real());
  const double fastest = std::max(std::abs(lambda[0]), std::abs(lambda[1]));
  if (!(slowest > 0.0)) return std::numeric_limits<double>::infinity();
  // 50 steps per time constant of the fastest mode, 40 time constants of the slowest (the
  // tail beyond is e^-40 of the peak); at most 4e6 steps (a stiffness ratio up to 2000).
  constexpr double kStepsPerFastest = 50.0, kSlowestSpans = 40.0, kMaxSteps = 4.0e6;
  const double horizon = kSlowestSpans / slowest;
  const double steps = std::min(kMaxSteps, std::ceil(horizon * fastest * kStepsPerFastest));
  const double dt = horizon / steps;
  // exp(A dt) by its Taylor series: ||A dt|| <= 1/50, so 10 terms are exact to rounding.
  Eigen::Matrix2d phi = Eigen::Matrix2d::Identity(), term = Eigen::Matrix2d::Identity();
  for (int i = 1; i <= 10; ++i) {
    term = term * a * dt / static_cast<double>(i);
    phi += term;
  }
  Eigen::Vector2d x = b;
  double previous = std::abs(c * x), sum = 0.0;
  for (double i = 0.0; i < steps; i += 1.0) {
    x = phi * x;
    const double h = std::abs(c * x);
    sum += 0.5 * (previous + h) * dt;  // trapezoid; h changes sign at most a few times
    previous = h;
  }
  return sum;
}

UltimateBound ultimate_bound(const AbsmcDoGains& g, double rho) {
  UltimateBound u;
  u.disturbance_rate_bound_m_per_s4 = rho;
  const double linear_gain = g.beta2 * std::pow(g.fal_linear_width_m_per_s2, g.fal_exponent - 1.0);
  Eigen::Matrix2d observer;
  observer << -g.beta1_per_s, 1.0, -linear_gain, 0.0;
  const Eigen::Vector2d rate_input(0.0, -1.0);
  u.observer_sliding_gain_s2 = impulse_response_l1_norm(observer, rate_input, {1.0, 0.0});
  u.observer_disturbance_gain_s = impulse_response_l1_norm(observer, rate_input, {0.0, 1.0});
  u.sliding_error_bound_m_per_s2 = u.observer_sliding_gain_s2 * rho;
  u.disturbance_error_bound_m_per_s3 = u.observer_disturbance_gain_s * rho;
  u.in_linear_zone = u.sliding_error_bound_m_per_s2 <= g.fal_linear_width_m_per_s2;
  u.surface_bound_m_per_s2 =
      std::max(0.0, u.disturbance_error_bound_m_per_s3 - g.switching_gain_m_per_s3) / g.k3_per_s;
  Eigen::Matrix2d errors;
  errors << -g.k1_per_s, 1.0, -(1.0 + g.c1_per_s2), -(g.k2_per_s + g.c2_per_s);
  u.position_gain_s2 = impulse_response_l1_norm(errors, {0.0, 1.0}, {1.0, 0.0});
  u.position_error_bound_m = u.position_gain_s2 * u.surface_bound_m_per_s2;
  return u;
}

StabilityCertificate certify(const AbsmcDoGains& gains, double rho) {
  StabilityCertificate c;
  c.q = lyapunov_matrix(gains);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(c.q, Eigen::EigenvaluesOnly);
  c.eigenvalues = solver.eigenvalues();
  c.lambda_min = c.eigenvalues.minCoeff();
  c.positive_definite = c.lambda_min > 0.0;
  c.determinant = c.q.determinant();
  c.condition30 = condition30(gains);
  c.condition30_holds = c.condition30 > 0.0;
  c.observer = observer_error_bound(gains, rho);
  return c;
}

}  // namespace hydrosteer::control
