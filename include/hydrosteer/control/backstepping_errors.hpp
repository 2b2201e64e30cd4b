#pragma once
/// \file
/// Error coordinates of the backstepping design (paper eqs. 10, 11, 16) and their time
/// derivatives, written out analytically from x = [x1, x2, x3] and the reference derivatives
/// (docs/controllers.md, "Backstepping steps"). Shared by ABC and ABSMC-DO.
///
///   e1 = x1 - yd                      de1 = x2 - yd'
///   a1 = -k1 e1 + yd'                 da1 = -k1 de1 + yd''
///   e2 = x2 - a1                      de2 = x3 - da1
///   a2 = -k2 e2 - e1 + da1            da2 = -k2 de2 - de1 + dda1,  dda1 = -k1 (x3 - yd'') + yd'''
///   e3 = x3 - a2
/// Because x1' = x2 and x2' = x3 exactly (kinematics), a1 and a2 contain no plant parameter and
/// da2 needs no x3': the only model-dependent equation is the last one (eq. 8).

#include "hydrosteer/control/types.hpp"

namespace hydrosteer::control {

/// Estimated or measured plant state [position, velocity, acceleration].
struct StateEstimate {
  double position_m = 0.0;
  double velocity_m_per_s = 0.0;
  double acceleration_m_per_s2 = 0.0;
};

struct BacksteppingErrors {
  double e1 = 0.0;   ///< position error, m
  double e2 = 0.0;   ///< velocity error to a1, m/s
  double e3 = 0.0;   ///< acceleration error to a2, m/s^2
  double de1 = 0.0;  ///< e1', m/s
  double de2 = 0.0;  ///< e2', m/s^2
  double a2 = 0.0;   ///< second virtual control, m/s^2
  double da2 = 0.0;  ///< a2', m/s^3
};

[[nodiscard]] inline BacksteppingErrors backstepping_errors(const StateEstimate& x,
                                                            const ReferenceSample& r, double k1,
                                                            double k2) noexcept {
  BacksteppingErrors out;
  out.e1 = x.position_m - r.position_m;
  out.de1 = x.velocity_m_per_s - r.velocity_m_per_s;
  const double a1 = -k1 * out.e1 + r.velocity_m_per_s;
  const double da1 = -k1 * out.de1 + r.acceleration_m_per_s2;
  out.e2 = x.velocity_m_per_s - a1;
  out.de2 = x.acceleration_m_per_s2 - da1;
  out.a2 = -k2 * out.e2 - out.e1 + da1;
  out.e3 = x.acceleration_m_per_s2 - out.a2;
  const double dda1 = -k1 * (x.acceleration_m_per_s2 - r.acceleration_m_per_s2) + r.jerk_m_per_s3;
  out.da2 = -k2 * out.de2 - out.de1 + dda1;
  return out;
}

}  // namespace hydrosteer::control
