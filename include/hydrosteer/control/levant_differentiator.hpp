#pragma once
/// \file
/// First-order robust exact differentiator (Levant 1998, "Robust exact differentiation via
/// sliding mode technique", Automatica 34(3); parameters from Levant 2003, Int. J. Control
/// 76(9/10)):
///   z0' = -lambda1 L^(1/2) |z0 - f|^(1/2) sgn(z0 - f) + z1
///   z1' = w - lambda0 L sgn(z0 - f)
/// z1 converges in finite time to f' when |f'' - w| <= L. `w` is an optional known part of f''
/// (the force-balance acceleration in the "measured" state acquisition): then L only has to
/// bound the error of that model, not the whole acceleration.
///
/// Discretisation: explicit Euler at the sampling period T (plus the exact T^2/2 term of the
/// held drift w). The differentiator is homogeneous,
/// and Levant (2003, thm. 3) shows that its sampled form stays stable for every T with accuracy
/// |z0 - f| <= mu0 L T^2 and |z1 - f'| <= mu1 L T; with measurement noise of magnitude eps the
/// velocity error is O(sqrt(L eps)). No sub-steps are needed: the sampled sgn() is the
/// intended behaviour, not an instability.

#include <array>
#include <cmath>

#include "hydrosteer/control/signal_math.hpp"

namespace hydrosteer::control {

class LevantDifferentiator {
 public:
  /// Levant (2003) recommends lambda1 = 1.5, lambda0 = 1.1 for the first-order differentiator.
  static constexpr double kLambda1 = 1.5;
  static constexpr double kLambda0 = 1.1;

  LevantDifferentiator() = default;
  LevantDifferentiator(double lipschitz, double period_s) noexcept
      : lipschitz_(lipschitz), sqrt_lipschitz_(std::sqrt(lipschitz)), period_s_(period_s) {}

  /// Starts at f with zero derivative on the next sample.
  void reset() noexcept { primed_ = false; }

  /// Consumes one sample f(t_k) and returns the derivative estimate z1(t_k). The state is then
  /// advanced to t_k+1 (z1(t_k) was formed from samples up to t_k-1: returning the advanced
  /// z1(t_k+1) instead would lead the true derivative by one period, an error of |f''| T).
  double update(double f, double known_second_derivative = 0.0) noexcept {
    if (!primed_) {
      z0_ = f;
      z1_ = 0.0;
      primed_ = true;
      return z1_;
    }
    const double estimate = z1_;
    const double sigma = z0_ - f;
    const double z0_rate =
        -kLambda1 * sqrt_lipschitz_ * std::sqrt(std::abs(sigma)) * sign(sigma) + z1_;
    const double z1_rate = known_second_derivative - kLambda0 * lipschitz_ * sign(sigma);
    // The known drift w enters as a held acceleration (exact for w constant over the period:
    // the T^2/2 term); explicit Euler alone would leave an O(w T) lag that L must not cover.
    z0_ += period_s_ * z0_rate + 0.5 * period_s_ * period_s_ * known_second_derivative;
    z1_ += period_s_ * z1_rate;
    return estimate;
  }

  /// A period without a sample: integrates the model z0' = z1, z1' = w without the
  /// correction (the sgn/sqrt terms need f(t_k)), so the state stays on the sampling grid.
  void predict(double known_second_derivative = 0.0) noexcept {
    if (!primed_) return;
    z0_ += period_s_ * z1_ + 0.5 * period_s_ * period_s_ * known_second_derivative;
    z1_ += period_s_ * known_second_derivative;
  }

  [[nodiscard]] double value() const noexcept { return z0_; }
  [[nodiscard]] double derivative() const noexcept { return z1_; }

  /// {z0, z1} (m, m/s), as controller_state.hpp asks; set_state leaves it primed.
  [[nodiscard]] std::array<double, 2> state() const noexcept { return {z0_, z1_}; }
  void set_state(const std::array<double, 2>& x) noexcept {
    z0_ = x[0];
    z1_ = x[1];
    primed_ = true;
  }

 private:
  double lipschitz_ = 1.0;
  double sqrt_lipschitz_ = 1.0;
  double period_s_ = 1.0e-3;
  double z0_ = 0.0;
  double z1_ = 0.0;
  bool primed_ = false;
};

}  // namespace hydrosteer::control
