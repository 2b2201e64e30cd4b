#pragma once
/// \file
/// Box projection for adaptation laws (Ioannou & Sun, Robust Adaptive Control, sec. 4.11;
/// Krstic, Kanellakopoulos & Kokotovic 1995, app. E). An estimate with an update rate `rate`
/// inside the box [lower, upper] moves freely; on a face it may only move inwards. For a
/// diagonal adaptation gain this keeps theta_tilde^T (Gamma^-1 Proj(Gamma tau) - tau) <= 0, so
/// the Lyapunov derivative of the unprojected law is not made worse, and the estimate never
/// leaves the box.

#include "hydrosteer/control/signal_math.hpp"

namespace hydrosteer::control {

struct ProjectionBox {
  double lower = 0.0;
  double upper = 0.0;
};

/// Rate after projection: zero when on a face and pointing outwards.
[[nodiscard]] inline double project_rate(double estimate, double rate,
                                         const ProjectionBox& box) noexcept {
  if (estimate >= box.upper && rate > 0.0) return 0.0;
  if (estimate <= box.lower && rate < 0.0) return 0.0;
  return rate;
}

/// One explicit Euler step of the projected law, then clamped into the box: the sampled law
/// can overshoot a face by at most one step, and the clamp is the discrete projection.
[[nodiscard]] inline double projected_step(double estimate, double rate, double step_s,
                                           const ProjectionBox& box) noexcept {
  return clamp_to(estimate + step_s * project_rate(estimate, rate, box), box.lower, box.upper);
}

/// Continuous dead zone: 0 for |x| <= width, x -+ width beyond (Ioannou & Sun sec. 8.5.4).
/// Adaptation on dead_zone(e, delta) stops inside the band the noise alone fills, and keeps
/// the sign and the Lyapunov argument of the law outside it.
[[nodiscard]] inline double dead_zone(double x, double width) noexcept {
  return x - clamp_symmetric(x, width);
}

}  // namespace hydrosteer::control
