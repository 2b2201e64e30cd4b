#include "hydrosteer/analysis/stability_report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"

namespace hydrosteer::analysis {
namespace {

const CertificateLine& line(const GainCertificate& c, std::string_view prefix) {
  for (const auto& l : c.lines) {
    if (l.condition.rfind(prefix, 0) == 0) return l;
  }
  static const CertificateLine none{"missing", Verdict::kNotChecked, "", false};
  ADD_FAILURE() << "no line starting with " << prefix;
  return none;
}

TEST(GainCertificate, PaperGainsPassTheLyapunovConditionsButFailEpsAndTheMargins) {
  const Experiment x = make_experiment(paper_scenario(PaperExperiment::kNoDisturbance));
  const GainCertificate c = certify_gains(x, control::AbsmcDoGains{}, "the paper's gains");
  EXPECT_EQ(line(c, "Q positive definite").verdict, Verdict::kPass);
  EXPECT_EQ(line(c, "condition (30)").verdict, Verdict::kPass);
  // rho from the scenario's noise-free run is far beyond the 8.9 m/s^4 eps covers.
  ASSERT_TRUE(c.disturbance_rate_bound_m_per_s4.has_value());
  EXPECT_GT(*c.disturbance_rate_bound_m_per_s4, 20.0);
  EXPECT_EQ(line(c, "switching gain").verdict, Verdict::kFail);
  EXPECT_EQ(line(c, "spectral radius").verdict, Verdict::kPass);
  EXPECT_EQ(line(c, "gain margin").verdict, Verdict::kFail);  // about 1.2 dB < 6 dB
  EXPECT_EQ(c.result, Verdict::kFail);
  EXPECT_NE(c.text.find("[FAIL] switching gain"), std::string::npos);
  EXPECT_NE(c.text.find("Result: FAIL"), std::string::npos);
  EXPECT_NE(c.text.find("frozen-time linearisation"), std::string::npos);
  EXPECT_NE(c.text.find("held at its operating-point value"), std::string::npos);
}

TEST(GainCertificate, AGivenRhoThatEpsCoversPassesTheSwitchingCondition) {
  const Experiment x = make_experiment(paper_scenario(PaperExperiment::kNoDisturbance));
  CertificateOptions options;
  options.disturbance_rate_bound_m_per_s4 = 1.0;  // eps = 0.5 covers 8.9 m/s^4
  options.min_gain_margin_dB = 1.0;
  options.min_delay_margin_periods = 0;
  const GainCertificate c = certify_gains(x, control::AbsmcDoGains{}, "test", options);
  EXPECT_EQ(line(c, "switching gain").verdict, Verdict::kPass);
  EXPECT_EQ(line(c, "gain margin").verdict, Verdict::kPass);
  EXPECT_EQ(line(c, "delay margin").verdict, Verdict::kPass);
  EXPECT_EQ(c.result, Verdict::kPass);
  // eps dominates the observer error: the sliding variable's bound is 0.
  ASSERT_TRUE(c.ultimate.has_value());
  EXPECT_EQ(c.ultimate->surface_bound_m_per_s2, 0.0);
  // The assumptions stay NOT CHECKED even when every condition passes.
  std::size_t assumptions = 0;
  for (const auto& l : c.lines) {
    if (!l.assumption) continue;
    ++assumptions;
    EXPECT_EQ(l.verdict, Verdict::kNotChecked) << l.condition;
  }
  EXPECT_GE(assumptions, 3u);
}

// What cannot be checked is NOT CHECKED, never PASS: ABC has no continuous-time certificate
// here, and with a sliding-mode differentiator (its sgn is not held) its sampled loop cannot be
// linearised either; nor can ABSMC-DO's with one. With its observer, ABC's sampled loop is
// analysed (it exposes its state).
TEST(GainCertificate, AnUncheckedConditionIsNotCheckedNeverPass) {
  const Experiment x = make_experiment(paper_scenario(PaperExperiment::kNoDisturbance));
  control::AbcGains abc_sliding;
  abc_sliding.state_acquisition = control::StateAcquisition::kDifferentiator;
  const GainCertificate abc = certify_gains(x, abc_sliding, "test");
  EXPECT_EQ(line(abc, "spectral radius").verdict, Verdict::kNotChecked);
  EXPECT_EQ(line(abc, "gain margin").verdict, Verdict::kNotChecked);
  EXPECT_EQ(abc.result, Verdict::kNotChecked);
  EXPECT_EQ(abc.text.find("[PASS]"), std::string::npos) << abc.text;
  const GainCertificate abc_observer = certify_gains(x, control::AbcGains{}, "the paper's gains");
  EXPECT_NE(line(abc_observer, "spectral radius").verdict, Verdict::kNotChecked);

  control::AbsmcDoGains sliding;
  sliding.state_acquisition = control::StateAcquisition::kDifferentiator;
  const GainCertificate d = certify_gains(x, sliding, "test");
  EXPECT_EQ(line(d, "spectral radius").verdict, Verdict::kNotChecked);
  EXPECT_NE(line(d, "spectral radius").detail.find("sliding-mode differentiator"),
            std::string::npos);
}

TEST(GainCertificate, UltimateBoundMatchesTheClosedFormForRealPoles) {
  // Real poles, nonnegative impulse responses: the L1 gains are the DC gains,
  //   D' -> z2 - D: beta1 / b2',  D' -> z1 - s: 1 / b2',  s -> e1: 1 / (k1 (k2 + c2) + 1 + c1).
  const control::AbsmcDoGains g;
  const double b2 = g.beta2 * std::pow(g.fal_linear_width_m_per_s2, g.fal_exponent - 1.0);
  const control::UltimateBound u = control::ultimate_bound(g, 100.0);
  EXPECT_NEAR(u.observer_disturbance_gain_s, g.beta1_per_s / b2, 1e-3 * g.beta1_per_s / b2);
  EXPECT_NEAR(u.observer_sliding_gain_s2, 1.0 / b2, 1e-3 / b2);
  const double dc = 1.0 / (g.k1_per_s * (g.k2_per_s + g.c2_per_s) + 1.0 + g.c1_per_s2);
  EXPECT_NEAR(u.position_gain_s2, dc, 1e-3 * dc);
  EXPECT_TRUE(u.in_linear_zone);
  EXPECT_NEAR(u.surface_bound_m_per_s2,
              (u.disturbance_error_bound_m_per_s3 - g.switching_gain_m_per_s3) / g.k3_per_s, 1e-12);
  // The steady error of observer_error_bound is the same number in the linear zone.
  EXPECT_NEAR(control::observer_error_bound(g, 100.0).disturbance_error_m_per_s3,
              u.disturbance_error_bound_m_per_s3, 1e-3 * u.disturbance_error_bound_m_per_s3);
  // A lightly damped pair: |h| changes sign, so the L1 norm exceeds the DC gain.
  Eigen::Matrix2d a;
  a << 0.0, 1.0, -100.0, -2.0;  // w = 10 rad/s, zeta = 0.1
  const double l1 = control::impulse_response_l1_norm(a, {0.0, 1.0}, {1.0, 0.0});
  EXPECT_GT(l1, 1.0 / 100.0 * 1.5);
  EXPECT_TRUE(std::isinf(control::impulse_response_l1_norm(-a, {0.0, 1.0}, {1.0, 0.0})));
}

}  // namespace
}  // namespace hydrosteer::analysis
