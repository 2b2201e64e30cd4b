#include <gtest/gtest.h>

#include <cmath>

#include "hydrosteer/control/backstepping_errors.hpp"
#include "hydrosteer/control/projection.hpp"
#include "hydrosteer/control/signal_math.hpp"

namespace hydrosteer::control {
namespace {

TEST(Fal, IsContinuousAtDeltaOddAndLinearInside) {
  const double a = 0.05, delta = 0.1;
  EXPECT_NEAR(fal(delta, a, delta), fal(delta * (1 + 1e-12), a, delta), 1e-9);
  EXPECT_DOUBLE_EQ(fal(-0.3, a, delta), -fal(0.3, a, delta));
  EXPECT_DOUBLE_EQ(fal(0.05, a, delta), 0.05 / std::pow(delta, 1 - a));
  EXPECT_DOUBLE_EQ(fal(2.0, a, delta), std::pow(2.0, a));
  EXPECT_EQ(fal(0.0, a, delta), 0.0);
}

TEST(SaturatedSign, IsLinearInTheLayerAndSignOutside) {
  EXPECT_DOUBLE_EQ(saturated_sign(0.5, 2.0), 0.25);
  EXPECT_DOUBLE_EQ(saturated_sign(-5.0, 2.0), -1.0);
  EXPECT_EQ(sign(0.0), 0.0);
}

TEST(Projection, KeepsTheEstimateInTheBoxAndOnlyBlocksOutwardRates) {
  const ProjectionBox box{-1.0, 1.0};
  double estimate = 0.9;
  for (int i = 0; i < 100; ++i) estimate = projected_step(estimate, 50.0, 1e-2, box);
  EXPECT_EQ(estimate, 1.0);
  EXPECT_EQ(project_rate(1.0, 3.0, box), 0.0);
  EXPECT_EQ(project_rate(1.0, -3.0, box), -3.0);  // inwards is free
  EXPECT_EQ(project_rate(0.0, 3.0, box), 3.0);
}

TEST(BacksteppingErrors, DerivativesMatchFiniteDifferencesAlongATrajectory) {
  // Along x(t) = (sin t, cos t, -sin t) and yd(t) = 0.5 sin 2t, the analytic e1', e2', a2'
  // must equal the numerical time derivatives of e1, e2, a2.
  const double k1 = 7.0, k2 = 3.0;
  const auto at = [&](double t) {
    const StateEstimate x{std::sin(t), std::cos(t), -std::sin(t)};
    const ReferenceSample r{0.5 * std::sin(2 * t), std::cos(2 * t), -2 * std::sin(2 * t),
                            -4 * std::cos(2 * t)};
    return backstepping_errors(x, r, k1, k2);
  };
  const double t = 0.7, h = 1e-6;
  const BacksteppingErrors now = at(t), plus = at(t + h), minus = at(t - h);
  EXPECT_NEAR(now.de1, (plus.e1 - minus.e1) / (2 * h), 1e-6);
  EXPECT_NEAR(now.de2, (plus.e2 - minus.e2) / (2 * h), 1e-6);
  EXPECT_NEAR(now.da2, (plus.a2 - minus.a2) / (2 * h), 1e-5);
  EXPECT_NEAR(now.e3, -std::sin(t) - now.a2, 1e-15);
}

}  // namespace
}  // namespace hydrosteer::control
