// `hydrosteer check gains`: the Lyapunov certificate of ABSMC-DO (paper Section 3.3, as
// corrected in docs/controllers.md): Q with its eigenvalues, condition (30), and the observer
// error requirement on eps. Without arguments: the paper's gains.
#include <array>
#include <iostream>
#include <memory>
#include <string>
#include <variant>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "commands.hpp"
#include "hydrosteer/control/gain_validation.hpp"
#include "hydrosteer/control/stability_certificate.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"

namespace hydrosteer::cli {

namespace {

struct GainOverride {
  const char* flag;
  double control::AbsmcDoGains::*member;
  const char* help;
};

constexpr GainOverride kOverrides[] = {
    {"--k1", &control::AbsmcDoGains::k1_per_s, "k1, 1/s"},
    {"--k2", &control::AbsmcDoGains::k2_per_s, "k2, 1/s"},
    {"--k3", &control::AbsmcDoGains::k3_per_s, "k3, 1/s"},
    {"--eps", &control::AbsmcDoGains::switching_gain_m_per_s3, "switching gain eps, m/s^3"},
    {"--c1", &control::AbsmcDoGains::c1_per_s2, "c1, 1/s^2"},
    {"--c2", &control::AbsmcDoGains::c2_per_s, "c2, 1/s"},
    {"--beta1", &control::AbsmcDoGains::beta1_per_s, "ESO beta1, 1/s"},
    {"--beta2", &control::AbsmcDoGains::beta2, "ESO beta2"},
    {"--a", &control::AbsmcDoGains::fal_exponent, "fal exponent a"},
    {"--delta", &control::AbsmcDoGains::fal_linear_width_m_per_s2, "fal linear width delta, m/s^2"},
};

std::string matrix_text(const Eigen::Matrix3d& q) {
  std::string text;
  for (int i = 0; i < 3; ++i) {
    text += fmt::format("    [{:12.4f} {:12.4f} {:12.4f}]\n", q(i, 0), q(i, 1), q(i, 2));
  }
  return text;
}

std::string render(const control::AbsmcDoGains& g, const control::StabilityCertificate& c,
                   bool rate_given, const std::string& source) {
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

void register_check_gains(CLI::App& app) {
  CLI::App* check = app.get_subcommand("check");
  CLI::App* cmd = check->add_subcommand(
      "gains",
      "Lyapunov certificate of ABSMC-DO: corrected Q (eq. 33), its eigenvalues and lambda_min, "
      "condition (30) as corrected, and the observer-error requirement on eps. Without "
      "arguments: the paper's gains (k1=200, k2=320, k3=40, eps=0.5, c1=1, c2=2, "
      "beta1=4000, beta2=8000, a=0.05, delta=0.1).");
  auto config = std::make_shared<std::string>();
  auto values = std::make_shared<std::array<double, std::size(kOverrides)>>();
  auto rate = std::make_shared<double>(0.0);
  cmd->add_option("--config", *config,
                  "Scenario TOML file or built-in name whose [controller] is absmc-do");
  std::array<CLI::Option*, std::size(kOverrides)> options{};
  for (std::size_t i = 0; i < std::size(kOverrides); ++i) {
    options[i] = cmd->add_option(kOverrides[i].flag, (*values)[i], kOverrides[i].help);
  }
  CLI::Option* rate_option = cmd->add_option(
      "--disturbance-rate-bound", *rate,
      "Assumed bound on |D'| (m/s^4): also checks eps against the observer's steady error");
  cmd->footer("Exit codes: 0 the certificate holds; 1 it fails; 2 invalid input.");
  cmd->callback([config, values, rate, options, rate_option] {
    control::AbsmcDoGains gains;
    std::string source = "the paper's gains";
    try {
      if (!config->empty()) {
        const sim::Scenario scenario = io::resolve_scenario(*config);
        const auto* configured = std::get_if<control::AbsmcDoGains>(&scenario.controller);
        if (configured == nullptr) {
          std::cerr << "error: " << *config << ": [controller] type must be 'absmc-do'\n";
          finish(kExitInvalidInput);
        }
        gains = *configured;
        source = "from " + *config;
      }
    } catch (const io::InputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      finish(kExitInvalidInput);
    }
    bool overridden = false;
    for (std::size_t i = 0; i < std::size(kOverrides); ++i) {
      if (options[i]->count() > 0) {
        gains.*(kOverrides[i].member) = (*values)[i];
        overridden = true;
      }
    }
    if (overridden) source += ", with command-line overrides";
    try {
      control::require_gains_within_bounds(gains);
    } catch (const std::invalid_argument& e) {
      std::cerr << "error: " << e.what() << "\n";
      finish(kExitInvalidInput);
    }
    const bool rate_given = rate_option->count() > 0;
    if (rate_given && !(*rate >= 0.0)) {
      std::cerr << "error: --disturbance-rate-bound must be >= 0 m/s^4\n";
      finish(kExitInvalidInput);
    }
    const control::StabilityCertificate c = control::certify(gains, *rate);
    std::cout << render(gains, c, rate_given, source);
    const bool pass = c.positive_definite && c.condition30_holds &&
                      (!rate_given || c.observer.switching_gain_sufficient);
    finish(pass ? kExitOk : kExitRunFailed);
  });
}

}  // namespace hydrosteer::cli
