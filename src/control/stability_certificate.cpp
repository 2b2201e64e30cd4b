#include "hydrosteer/control/stability_certificate.hpp"

#include <cmath>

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
