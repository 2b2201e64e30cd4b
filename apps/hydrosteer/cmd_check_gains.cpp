// `hydrosteer check gains`: the Lyapunov certificate of ABSMC-DO (paper Section 3.3, as
// corrected in docs/controllers.md): Q with its eigenvalues, condition (30), and the observer
// error requirement on eps. Without arguments: the paper's gains.
#include <array>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>

#include "commands.hpp"
#include "hydrosteer/analysis/stability_report.hpp"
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
    const bool rate_given = rate_option->count() > 0;
    try {
      const analysis::StabilityReport report = analysis::absmc_do_stability_report(
          gains, rate_given ? std::optional<double>(*rate) : std::nullopt, source);
      std::cout << report.text;
      finish(report.pass ? kExitOk : kExitRunFailed);
    } catch (const std::invalid_argument& e) {
      std::cerr << "error: " << e.what() << "\n";
      finish(kExitInvalidInput);
    }
  });
}

}  // namespace hydrosteer::cli
