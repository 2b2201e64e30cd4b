#pragma once
/// \file
/// Kinematic observer of position, velocity and an acceleration bias, driven by the
/// force-balance acceleration from the measured pressures:
///   p' = v,   v' = a_fb + b,   b' = 0       (b: what the force balance misses, e.g. -F_L/m)
/// Discrete form at the sampling period T (exact for piecewise-constant a_fb):
///   predicted  x_k|k-1 = F x_k-1|k-1 + G a_k-1,  F = [[1, T, T^2/2], [0, 1, T], [0, 0, 1]],
///                                                 G = [T^2/2, T, 0]
///   corrected  x_k|k   = x_k|k-1 + l (y_k - p_k|k-1)
/// The gain l places the three eigenvalues of F (I - l H), H = [1, 0, 0], at
/// z = exp(-omega T) (a triple pole, critically damped); with q = 1 - exp(-omega T):
///   l1 = 1 - (1 - q)^3,   l2 = 3 q^2 (2 - q) / (2 T),   l3 = q^3 / T^2
/// (derived symbolically; docs/controllers.md). Unlike a differentiator on position alone, the
/// observer integrates the measured acceleration, so its velocity noise comes mostly from the
/// pressure sensors, and the bias state removes the steady velocity error a constant load
/// force would otherwise cause.

#include <array>
#include <cmath>

namespace hydrosteer::control {

class KinematicObserver {
 public:
  KinematicObserver() = default;
  KinematicObserver(double bandwidth_rad_per_s, double period_s) noexcept : period_s_(period_s) {
    const double q = 1.0 - std::exp(-bandwidth_rad_per_s * period_s);
    l1_ = 1.0 - (1.0 - q) * (1.0 - q) * (1.0 - q);
    l2_ = 3.0 * q * q * (2.0 - q) / (2.0 * period_s);
    l3_ = q * q * q / (period_s * period_s);
  }

  void reset() noexcept { primed_ = false; }

  /// Corrects with the position sample y_k; returns nothing, read the estimates after it.
  void correct(double position_m) noexcept {
    if (!primed_) {
      p_ = position_m;
      v_ = b_ = 0.0;
      primed_ = true;
      return;
    }
    const double innovation = position_m - p_;
    p_ += l1_ * innovation;
    v_ += l2_ * innovation;
    b_ += l3_ * innovation;
  }

  /// Predicts to the next sample with the acceleration a_k held over the period. Called alone
  /// (no correct() before it) for a period without a usable sample: x_k+1|k-1 = F x_k|k-1 + G a.
  /// Before the first sample there is no state to predict.
  void predict(double acceleration_m_per_s2) noexcept {
    if (!primed_) return;
    const double T = period_s_;
    const double a = acceleration_m_per_s2 + b_;
    p_ += T * v_ + 0.5 * T * T * a;
    v_ += T * a;
  }

  [[nodiscard]] double position() const noexcept { return p_; }
  [[nodiscard]] double velocity() const noexcept { return v_; }
  [[nodiscard]] double bias() const noexcept { return b_; }

  /// {p, v, b} (m, m/s, m/s^2), as controller_state.hpp asks; set_state leaves it primed.
  [[nodiscard]] std::array<double, 3> state() const noexcept { return {p_, v_, b_}; }
  void set_state(const std::array<double, 3>& x) noexcept {
    p_ = x[0];
    v_ = x[1];
    b_ = x[2];
    primed_ = true;
  }

 private:
  double period_s_ = 1.0e-3;
  double l1_ = 0.0, l2_ = 0.0, l3_ = 0.0;
  double p_ = 0.0, v_ = 0.0, b_ = 0.0;
  bool primed_ = false;
};

}  // namespace hydrosteer::control
