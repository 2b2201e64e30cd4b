#include "hydrosteer/analysis/stability_report.hpp"

#include <stdexcept>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "hydrosteer/control/gain_validation.hpp"
#include "hydrosteer/control/stability_certificate.hpp"

namespace hydrosteer::analysis {

namespace {

std::string matrix_text(const Eigen::Matrix3d& q) {
  std::string text;
  for (int i = 0; i < 3; ++i) {
    text += fmt::format("    [{:12.4f} {:12.4f} {:12.4f}]\n", q(i, 0), q(i, 1), q(i, 2));
  }
  return text;
}

std::string render(const control::AbsmcDoGains& g, const control::StabilityCertificate& c,
                   bool rate_given, std::string_view source) {
  std::string t = fmt::format("ABSMC-DO stability certificate ({})\n\n", source);
  t += fmt::format(
      "Gains: k1 = {:g}, k2 = {:g}, k3 = {:g} 1/s; c1 = {:g} 1/s^2, c2 = {:g} 1/s; eps = {:g} "
      "m/s^3; beta1 = {:g}, beta2 = {:g}, a = {:g}, delta = {:g}\n\n",
      g.k1_per_s, g.k2_per_s, g.k3_per_s, g.c1_per_s2, g.c2_per_s, g.switching_gain_m_per_s3,
      g.beta1_per_s, g.beta2, g.fal_exponent, g.fal_linear_width_m_per_s2);
  t += "V = e1^2/2 + e2^2/2 + s^2/2, s = c1 e1 + c2 e2 + e3;  V' = -e^T Q e - eps|s| + s(D - z2)\n";
  t += "Q (corrected eq. 33: c1^2 and c2^2 on the diagonal):\n" + matrix_text(c.q);
  t += fmt::format("  eigenvalues        {:.4f}  {:.4f}  {:.4f}\n", c.eigenvalues[0],
                   c.eigenvalues[1], c.eigenvalues[2]);
  t += fmt::format("  lambda_min(Q)      {:.4f}   -> Q {}\n", c.lambda_min,
                   c.positive_definite ? "positive definite: PASS" : "NOT positive definite: FAIL");
  t += fmt::format(
      "  condition (30), corrected: k1 k2 k3 + k1 k3 c2 - (k1 + k3 c1^2)/4 = {:.6g} (= det Q "
      "{:.6g}) -> {}\n",
      c.condition30, c.determinant, c.condition30_holds ? "PASS" : "FAIL");
  const auto& o = c.observer;
  t += "\nObserver-error requirement (eqs. 25-28 corrected; eps must exceed |D - z2|):\n";
  t += "  steady |z2 - D| = beta1 |z1 - s|, |z1 - s| = |D'| delta^(1-a) / beta2 in the linear zone\n";
  t += "  of fal, (|D'| / beta2)^(1/a) outside it.\n";
  t += fmt::format("  eps = {:g} m/s^3 covers |D'| <= {:.4g} m/s^4\n", g.switching_gain_m_per_s3,
                   o.max_covered_disturbance_rate_m_per_s4);
  if (rate_given) {
    t += fmt::format(
        "  for |D'| <= {:g} m/s^4: |z1 - s| = {:.4g} m/s^2 ({} zone), |z2 - D| = {:.4g} m/s^3 "
        "-> eps {}\n",
        o.disturbance_rate_bound_m_per_s4, o.sliding_error_m_per_s2,
        o.in_linear_zone ? "linear" : "nonlinear", o.disturbance_error_m_per_s3,
        o.switching_gain_sufficient ? "sufficient: PASS" : "too small: FAIL");
  }
  const bool pass = c.positive_definite && c.condition30_holds &&
                    (!rate_given || o.switching_gain_sufficient);
  t += fmt::format("\nResult: {}\n", pass ? "PASS" : "FAIL");
  return t;
}

}  // namespace

StabilityReport absmc_do_stability_report(const control::AbsmcDoGains& gains,
                                          std::optional<double> disturbance_rate_bound_m_per_s4,
                                          std::string_view source) {
  control::require_gains_within_bounds(gains);
  const bool rate_given = disturbance_rate_bound_m_per_s4.has_value();
  if (rate_given && !(*disturbance_rate_bound_m_per_s4 >= 0.0)) {
    throw std::invalid_argument("--disturbance-rate-bound must be >= 0 m/s^4");
  }
  const control::StabilityCertificate c =
      control::certify(gains, disturbance_rate_bound_m_per_s4.value_or(0.0));
  const bool pass = c.positive_definite && c.condition30_holds &&
                    (!rate_given || c.observer.switching_gain_sufficient);
  return StabilityReport{render(gains, c, rate_given, source), pass};
}

}  // namespace hydrosteer::analysis
