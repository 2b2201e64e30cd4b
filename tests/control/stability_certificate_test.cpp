#include "hydrosteer/control/stability_certificate.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hydrosteer::control {
namespace {

TEST(StabilityCertificate, PaperGainsGiveTheCorrectedEigenvalues) {
  const StabilityCertificate c = certify(AbsmcDoGains{}, 0.0);
  // Corrected Q (c1^2, c2^2 on the diagonal); the paper's printed Q (33) would give others.
  EXPECT_NEAR(c.eigenvalues[0], 22.8256, 1e-3);
  EXPECT_NEAR(c.eigenvalues[1], 216.9191, 1e-3);
  EXPECT_NEAR(c.eigenvalues[2], 520.2553, 1e-3);
  EXPECT_TRUE(c.positive_definite);
  EXPECT_DOUBLE_EQ(c.q(1, 1), 320.0 + 40.0 * 4.0);
  EXPECT_DOUBLE_EQ(c.q(1, 2), 40.0 * 2.0 - 0.5);
}

TEST(StabilityCertificate, Condition30IsTheDeterminantOfTheCorrectedQ) {
  AbsmcDoGains small;
  small.k1_per_s = 0.3;
  small.k2_per_s = 0.2;
  small.k3_per_s = 0.7;
  small.switching_gain_m_per_s3 = 0.5;
  small.c1_per_s2 = 3.0;
  small.c2_per_s = 0.1;
  for (const AbsmcDoGains& g : {AbsmcDoGains{}, small}) {
    const StabilityCertificate c = certify(g, 0.0);
    EXPECT_NEAR(c.condition30, c.determinant, 1e-9 * std::max(1.0, std::abs(c.determinant)));
  }
}

TEST(StabilityCertificate, ViolatingGainsFail) {
  // k1 k2 k3 + k1 k3 c2 - (k1 + k3 c1^2)/4 with k1 = 1, k2 = 0.01, k3 = 0.1, c1 = 3, c2 = 0.01:
  // 0.001 + 0.001 - (1 + 0.9)/4 < 0, so Q is indefinite.
  AbsmcDoGains g;
  g.k1_per_s = 1.0;
  g.k2_per_s = 0.01;
  g.k3_per_s = 0.1;
  g.c1_per_s2 = 3.0;
  g.c2_per_s = 0.01;
  const StabilityCertificate c = certify(g, 0.0);
  EXPECT_FALSE(c.condition30_holds);
  EXPECT_FALSE(c.positive_definite);
  EXPECT_LT(c.lambda_min, 0.0);
  EXPECT_FALSE(c.passes());
}

TEST(ObserverErrorBound, FollowsTheCorrectedEquation28) {
  const AbsmcDoGains g;  // beta1 = 4000, beta2 = 8000, a = 0.05, delta = 0.1
  // Linear zone: |z1 - s| = rho delta^(1-a) / beta2, |z2 - D| = beta1 |z1 - s|.
  const ObserverErrorBound small = observer_error_bound(g, 5.0);
  EXPECT_TRUE(small.in_linear_zone);
  EXPECT_NEAR(small.sliding_error_m_per_s2, 5.0 * std::pow(0.1, 0.95) / 8000.0, 1e-15);
  EXPECT_NEAR(small.disturbance_error_m_per_s3, 4000.0 * small.sliding_error_m_per_s2, 1e-12);
  EXPECT_TRUE(small.switching_gain_sufficient);  // 0.28 < eps = 0.5
  // Outside: |z1 - s| = (rho/beta2)^(1/a) (a quotient; the paper prints a product).
  const ObserverErrorBound large = observer_error_bound(g, 1.0e4);
  EXPECT_FALSE(large.in_linear_zone);
  EXPECT_NEAR(large.sliding_error_m_per_s2, std::pow(1.0e4 / 8000.0, 20.0), 1e-9);
  EXPECT_FALSE(large.switching_gain_sufficient);
  // eps = 0.5 covers |D'| up to 0.5/4000 * 8000 / 0.1^0.95 = 8.9 m/s^4.
  EXPECT_NEAR(small.max_covered_disturbance_rate_m_per_s4, 1.0 / std::pow(0.1, 0.95), 1e-9);
  EXPECT_NEAR(observer_error_bound(g, small.max_covered_disturbance_rate_m_per_s4)
                  .disturbance_error_m_per_s3,
              0.5, 1e-12);
}

}  // namespace
}  // namespace hydrosteer::control
