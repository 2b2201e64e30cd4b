#pragma once
/// \file
/// Small scalar functions shared by the nonlinear controllers: sign, saturation, the boundary
/// layer sign, and the ESO's fal function (paper eq. 24). All noexcept, allocation-free.

#include <cmath>

namespace hydrosteer::control {

/// sgn(x) with sgn(0) = 0.
[[nodiscard]] inline double sign(double x) noexcept {
  return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
}

/// x limited to [-limit, limit] (limit >= 0).
[[nodiscard]] inline double clamp_symmetric(double x, double limit) noexcept {
  return x > limit ? limit : (x < -limit ? -limit : x);
}

/// x limited to [lower, upper].
[[nodiscard]] inline double clamp_to(double x, double lower, double upper) noexcept {
  return x > upper ? upper : (x < lower ? lower : x);
}

/// Boundary-layer replacement of sgn(s): s/width inside |s| <= width, sgn(s) outside.
/// Trades the exact sliding mode for a band of width `width` and removes the chattering that
/// a sampled sgn() produces (Slotine & Li, Applied Nonlinear Control, sec. 7.3).
[[nodiscard]] inline double saturated_sign(double s, double width) noexcept {
  return clamp_symmetric(s / width, 1.0);
}

/// fal(e, a, delta) of the extended state observer (paper eq. 24, written there as eta):
///   |e|^a sgn(e)          for |e| > delta,
///   e / delta^(1 - a)     for |e| <= delta,
/// continuous at |e| = delta. 0 < a < 1 makes the gain large for small errors.
[[nodiscard]] inline double fal(double e, double a, double delta) noexcept {
  const double magnitude = std::abs(e);
  if (magnitude > delta) return std::pow(magnitude, a) * sign(e);
  return e / std::pow(delta, 1.0 - a);
}

}  // namespace hydrosteer::control
