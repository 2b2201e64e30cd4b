#pragma once
/// \file
/// Second-order extended state observer of the sliding variable (paper eqs. 22-24, corrected):
///   z1' = z2 + phi - beta1 (z1 - s)              phi = c1 e1' + c2 e2' + f0 - a2' + g0 u
///   z2' = -beta2 fal(z1 - s, a, delta)           (the paper prints beta1 here: a typo)
/// z1 tracks s, z2 the compound disturbance D of s' = phi + D (eq. 20).
///
/// Discretisation. With the paper's gains beta1 T = 4 at T = 1 ms: explicit Euler of the
/// -beta1 (z1 - s) term has the multiplier 1 - beta1 T = -3 and diverges. Each of the N
/// sub-steps of length h = T/N (s and phi held over the period, as the sampled loop sees them)
/// is therefore semi-implicit: z1 by backward Euler of the stiff linear term, z2 with the
/// updated z1,
///   z1+ = (z1 + h (z2 + phi + beta1 s)) / (1 + h beta1)
///   z2+ = z2 - h beta2 fal(z1+ - s, a, delta)
/// For the linear part of fal (|z1 - s| <= delta) the error map has the matrix
/// [[1/(1+h b1), h/(1+h b1)], [-h b2'/(1+h b1), 1 - h^2 b2'/(1+h b1)]], b2' = b2/delta^(1-a),
/// has determinant 1/(1 + h b1) < 1, and (Jury) both eigenvalues lie inside the unit circle iff
/// h^2 b2' < 2 (2 + h b1) -- any beta1, and for the paper's gains at h = 1 ms the eigenvalues
/// are 0.982 and 0.204 (docs/controllers.md). Explicit Euler would need h < 2/beta1 = 0.5 ms.

#include <array>

#include "hydrosteer/control/signal_math.hpp"

namespace hydrosteer::control {

struct ObserverGains {
  double beta1_per_s = 4000.0;
  double beta2 = 8000.0;        ///< gain of fal(), (m/s^3) / (m/s^2)^a
  double fal_exponent = 0.05;   ///< a in (0, 1)
  double fal_linear_width = 0.1;  ///< delta, m/s^2
};

class ExtendedStateObserver {
 public:
  ExtendedStateObserver() = default;
  ExtendedStateObserver(const ObserverGains& gains, double period_s, int substeps) noexcept
      : gains_(gains), substep_s_(period_s / substeps), substeps_(substeps) {}

  void reset() noexcept { primed_ = false; z1_ = z2_ = 0.0; }

  /// First sample after reset: z1 = s, z2 = 0 (no disturbance known).
  void prime(double s) noexcept {
    if (!primed_) {
      z1_ = s;
      z2_ = 0.0;
      primed_ = true;
    }
  }

  /// Propagates over one control period with s and the known rate phi held.
  void propagate(double s, double phi) noexcept {
    const double h = substep_s_;
    const double b1 = gains_.beta1_per_s;
    for (int i = 0; i < substeps_; ++i) {
      z1_ = (z1_ + h * (z2_ + phi + b1 * s)) / (1.0 + h * b1);
      z2_ -= h * gains_.beta2 * fal(z1_ - s, gains_.fal_exponent, gains_.fal_linear_width);
    }
  }

  /// A period without s (a dropped sample): the time update z1' = z2 + phi, z2' = 0 alone,
  /// over the N sub-steps, with phi held; nothing before the first sample.
  void predict(double phi) noexcept {
    if (!primed_) return;
    z1_ += substep_s_ * static_cast<double>(substeps_) * (z2_ + phi);
  }

  void set_gains(const ObserverGains& gains) noexcept { gains_ = gains; }
  [[nodiscard]] double z1() const noexcept { return z1_; }
  [[nodiscard]] double z2() const noexcept { return z2_; }

  /// {z1, z2} (m/s^2, m/s^3), as controller_state.hpp asks; set_state leaves it primed.
  [[nodiscard]] std::array<double, 2> state() const noexcept { return {z1_, z2_}; }
  void set_state(const std::array<double, 2>& x) noexcept {
    z1_ = x[0];
    z2_ = x[1];
    primed_ = true;
  }

 private:
  ObserverGains gains_;
  double substep_s_ = 1.0e-3;
  int substeps_ = 1;
  double z1_ = 0.0;
  double z2_ = 0.0;
  bool primed_ = false;
};

}  // namespace hydrosteer::control
