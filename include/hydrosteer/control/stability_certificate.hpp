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

[[nodiscard]] Eigen::Matrix3d lyapunov_matrix(const AbsmcDoGains& gains) noexcept;
[[nodiscard]] double condition30(const AbsmcDoGains& gains) noexcept;
[[nodiscard]] ObserverErrorBound observer_error_bound(const AbsmcDoGains& gains,
                                                      double disturbance_rate_bound_m_per_s4) noexcept;
[[nodiscard]] StabilityCertificate certify(const AbsmcDoGains& gains,
                                           double disturbance_rate_bound_m_per_s4);

}  // namespace hydrosteer::control
