#pragma once
/// \file
/// Lyapunov certificate of ABSMC-DO (paper Section 3.3, corrected; docs/controllers.md).
/// With V = V2 + s^2/2, s = c1 e1 + c2 e2 + e3 and the corrected law,
///   V' = -k1 e1^2 - k2 e2^2 + e2 e3 - k3 s^2 - eps |s| + s (D - z2) = -e^T Q e - eps|s| + s(D - z2)
///   Q = [[k1 + k3 c1^2, k3 c1 c2,      k3 c1     ],
///        [k3 c1 c2,     k2 + k3 c2^2,  k3 c2 - 1/2],
///        [k3 c1,        k3 c2 - 1/2,   k3        ]]          (paper eq. 33 prints c1, c2)
///   det Q = k1 k2 k3 + k1 k3 c2 - (k1 + k3 c1^2)/4           (condition 30 with k3, not eps)
/// The leading minors k1 + k3 c1^2 and k1 k2 + k1 k3 c2^2 + k2 k3 c1^2 are positive for positive
/// gains, so Q > 0 iff det Q > 0. Robustness: eps |s| must dominate s (D - z2), i.e.
/// eps > |D - z2|. In steady state of the observer error (eqs. 25-28, corrected) for a bound
/// |D'| <= rho:  fal(z1 - s) = -D'/beta2 and |z2 - D| = beta1 |z1 - s| with
///   |z1 - s| = rho delta^(1-a) / beta2          if that is <= delta (linear zone of fal),
///   |z1 - s| = (rho / beta2)^(1/a)              otherwise          (eq. 28 prints a product).

#include <Eigen/Dense>

#include "hydrosteer/control/absmc_do.hpp"

namespace hydrosteer::control {

struct ObserverErrorBound {
  double disturbance_rate_bound_m_per_s4 = 0.0;  ///< rho, the assumed bound on |D'|
  double sliding_error_m_per_s2 = 0.0;           ///< steady |z1 - s|
  double disturbance_error_m_per_s3 = 0.0;       ///< steady |z2 - D|, what eps must exceed
  bool in_linear_zone = true;
  bool switching_gain_sufficient = false;        ///< eps > |z2 - D|
  /// Largest rho for which the configured eps still exceeds |z2 - D|.
  double max_covered_disturbance_rate_m_per_s4 = 0.0;
};

struct StabilityCertificate {
  Eigen::Matrix3d q;
  Eigen::Vector3d eigenvalues;  ///< ascending
  double lambda_min = 0.0;
  bool positive_definite = false;
  double determinant = 0.0;
  double condition30 = 0.0;     ///< k1 k2 k3 + k1 k3 c2 - (k1 + k3 c1^2)/4, equals det Q
  bool condition30_holds = false;
  ObserverErrorBound observer;
  [[nodiscard]] bool passes() const noexcept {
    return positive_definite && condition30_holds && observer.switching_gain_sufficient;
  }
};

/// The ultimate bound that a disturbance-rate bound |D'| <= rho implies, in continuous time and
/// in fal's linear zone (docs/controllers.md, "Ultimate bound"):
///   ESO error (eqs. 25-27, linear zone, b2' = beta2 / delta^(1-a)):
///     (z1 - s)' = (z2 - D) - beta1 (z1 - s),   (z2 - D)' = -b2' (z1 - s) - D'
///     so |z2 - D| <= ||h_{D' -> z2 - D}||_1 rho, |z1 - s| <= ||h_{D' -> z1 - s}||_1 rho
///     (the L1 norms of the impulse responses; for real poles they equal the steady values
///     beta1 rho / b2' and rho / b2' of observer_error_bound);
///   sliding variable: s' = -k3 s - eps sgn(s) + (D - z2), so ultimately
///     |s| <= max(0, |z2 - D| - eps) / k3;
///   position error: e1' = -k1 e1 + e2, e2' = -(1 + c1) e1 - (k2 + c2) e2 + s (eqs. 10-18), so
///     |e1| <= ||h_{s -> e1}||_1 |s|.
/// It holds when |z1 - s| stays in the linear zone (|z1 - s| <= delta, `in_linear_zone`); it
/// assumes the true state, exact g0 and continuous time, which the sampled-loop analysis
/// (analysis/sampled_loop.hpp) and not this bound addresses.
struct UltimateBound {
  double disturbance_rate_bound_m_per_s4 = 0.0;        ///< rho
  double observer_sliding_gain_s2 = 0.0;               ///< ||h_{D' -> z1 - s}||_1
  double observer_disturbance_gain_s = 0.0;            ///< ||h_{D' -> z2 - D}||_1
  double sliding_error_bound_m_per_s2 = 0.0;           ///< |z1 - s| <=
  double disturbance_error_bound_m_per_s3 = 0.0;       ///< |z2 - D| <=
  bool in_linear_zone = false;                         ///< |z1 - s| bound <= delta
  double surface_bound_m_per_s2 = 0.0;                 ///< |s| <=
  double position_gain_s2 = 0.0;                       ///< ||h_{s -> e1}||_1
  double position_error_bound_m = 0.0;                 ///< |e1| <=
};

/// L1 norm of the impulse response c exp(A t) b of a stable 2x2 system (infinity when A is not
/// Hurwitz), integrated on a grid fine against its fastest mode and long against its slowest.
[[nodiscard]] double impulse_response_l1_norm(const Eigen::Matrix2d& a, const Eigen::Vector2d& b,
                                              const Eigen::RowVector2d& c);

[[nodiscard]] UltimateBound ultimate_bound(const AbsmcDoGains& gains,
                                           double disturbance_rate_bound_m_per_s4);

[[nodiscard]] Eigen::Matrix3d lyapunov_matrix(const AbsmcDoGains& gains) noexcept;
[[nodiscard]] double condition30(const AbsmcDoGains& gains) noexcept;
[[nodiscard]] ObserverErrorBound observer_error_bound(const AbsmcDoGains& gains,
                                                      double disturbance_rate_bound_m_per_s4) noexcept;
[[nodiscard]] StabilityCertificate certify(const AbsmcDoGains& gains,
                                           double disturbance_rate_bound_m_per_s4);

}  // namespace hydrosteer::control
