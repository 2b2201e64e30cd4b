// `hydrosteer check gains`: the gain certificate of a controller on a scenario
// (analysis::certify_gains, the same function the report's certificate table comes from):
// ABSMC-DO's continuous-time conditions (paper Section 3.3, corrected), the ultimate bound that
// the disturbance-rate bound implies, and the sampled-loop analysis of the loop as it runs on
// the scenario. Every line says PASS, FAIL or NOT CHECKED.
#include <array>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "commands.hpp"
#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/stability_report.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/gains_file.hpp"
#include "hydrosteer/app/simulate.hpp"

namespace hydrosteer::cli {

namespace {

/// Exit code when no condition failed but one could not be checked.
constexpr int kExitNotChecked = 4;

struct GainOverride {
  const char* flag;
  double control::AbsmcDoGains::*member;
  const char* help;
};

constexpr GainOverride kOverrides[] = {
    {"--k1", &control::AbsmcDoGains::k1_per_s, "ABSMC-DO k1, 1/s"},
    {"--k2", &control::AbsmcDoGains::k2_per_s, "ABSMC-DO k2, 1/s"},
    {"--k3", &control::AbsmcDoGains::k3_per_s, "ABSMC-DO k3, 1/s"},
    {"--eps", &control::AbsmcDoGains::switching_gain_m_per_s3, "ABSMC-DO switching gain eps, m/s^3"},
    {"--c1", &control::AbsmcDoGains::c1_per_s2, "ABSMC-DO c1, 1/s^2"},
    {"--c2", &control::AbsmcDoGains::c2_per_s, "ABSMC-DO c2, 1/s"},
    {"--beta1", &control::AbsmcDoGains::beta1_per_s, "ESO beta1, 1/s"},
    {"--beta2", &control::AbsmcDoGains::beta2, "ESO beta2"},
    {"--a", &control::AbsmcDoGains::fal_exponent, "fal exponent a"},
    {"--delta", &control::AbsmcDoGains::fal_linear_width_m_per_s2, "fal linear width delta, m/s^2"},
};

struct CheckGainsOptions {
  std::string config;
  std::vector<std::string> sets;
  std::string controller;
  std::string gains;
  std::array<double, std::size(kOverrides)> values{};
  double rate = 0.0;
  analysis::CertificateOptions certificate;
};

}  // namespace

void register_check_gains(CLI::App& app) {
  CLI::App* check = app.get_subcommand("check");
  auto o = std::make_shared<CheckGainsOptions>();
  CLI::App* cmd = check->add_subcommand(
      "gains",
      fmt::format(
          "Gain certificate of the scenario's controller: for ABSMC-DO the continuous-time "
          "conditions of the paper (corrected Q of eq. 33, condition 30, eps against the "
          "observer error) and the ultimate bound that rho = sup|D'| implies; for every "
          "controller that exposes its state the sampled-loop analysis (spectral radius of the "
          "linearised one-period map at operating points of a noise-free run, gain margin, delay "
          "margin) with the scenario's period, latency and valve. Each line is PASS, FAIL or NOT "
          "CHECKED. Without --config: {} (the paper's ABSMC-DO gains).",
          app::kDefaultSimulateScenario));
  add_scenario_options(*cmd, o->config, o->sets);
  cmd->add_option("--controller", o->controller,
                  fmt::format("Replace the scenario's controller by this type with the paper's "
                              "published gains: {}",
                              fmt::join(io::controller_type_names(), ", ")));
  cmd->add_option("--gains", o->gains,
                  "Gains JSON as `tune` and `reproduce` write it (e.g. the tuned gains): the "
                  "controller of the scenario's type from it");
  std::array<CLI::Option*, std::size(kOverrides)> options{};
  for (std::size_t i = 0; i < std::size(kOverrides); ++i) {
    options[i] = cmd->add_option(kOverrides[i].flag, o->values[i], kOverrides[i].help);
  }
  CLI::Option* rate_option = cmd->add_option(
      "--disturbance-rate-bound", o->rate,
      "rho, the bound on |D'| (m/s^4) for the eps condition and the ultimate bound; default: "
      "the 99th percentile of |dD/dt| along a noise-free run of the scenario");
  cmd->add_option("--min-gain-margin-dB", o->certificate.min_gain_margin_dB,
                  "Gain margin the sampled loop must have")
      ->capture_default_str();
  cmd->add_option("--min-delay-margin-periods", o->certificate.min_delay_margin_periods,
                  "Added delay (whole control periods) the sampled loop must tolerate")
      ->capture_default_str()
      ->check(CLI::Range(0, 20));
  cmd->add_option("--operating-points", o->certificate.sampled.operating_points,
                  "Instants of the noise-free run at which the loop is linearised")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->footer(
      "Exit codes: 0 every condition checked passed (the assumptions listed stay NOT CHECKED); "
      "1 a condition failed; 2 invalid input; 3 internal error; 4 none failed but a condition "
      "could not be checked.");
  cmd->callback([o, options, rate_option] {
    sim::Scenario scenario;
    sim::LoadedInputs inputs;
    std::string source = "the scenario's gains";
    try {
      scenario = io::resolve_scenario(
          o->config.empty() ? std::string(app::kDefaultSimulateScenario) : o->config,
          parse_overrides(o->sets), &inputs);
      if (!o->controller.empty()) {
        io::override_controller(scenario, o->controller);
        source = "the paper's gains";
      }
      if (!o->gains.empty()) {
        io::apply_gains_file(scenario, o->gains);
        source = "from " + o->gains;
      }
    } catch (const io::InputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      finish(kExitInvalidInput);
    }
    if (o->config.empty() && o->controller.empty() && o->gains.empty()) source = "the paper's gains";
    if (scenario.open_loop) {
      std::cerr << "error: the scenario is open loop: there is no controller to certify (choose "
                   "one with --controller)\n";
      finish(kExitInvalidInput);
    }
    bool overridden = false;
    for (std::size_t i = 0; i < std::size(kOverrides); ++i) {
      if (options[i]->count() == 0) continue;
      auto* g = std::get_if<control::AbsmcDoGains>(&scenario.controller);
      if (g == nullptr) {
        std::cerr << "error: " << kOverrides[i].flag
                  << " sets an ABSMC-DO gain, but the controller is not absmc-do\n";
        finish(kExitInvalidInput);
      }
      g->*(kOverrides[i].member) = o->values[i];
      overridden = true;
    }
    if (overridden) source += ", with command-line overrides";
    if (rate_option->count() > 0) o->certificate.disturbance_rate_bound_m_per_s4 = o->rate;
    try {
      const analysis::Experiment experiment = analysis::make_experiment(scenario, inputs);
      const analysis::GainCertificate c =
          analysis::certify_gains(experiment, scenario.controller, source, o->certificate);
      std::cout << c.text;
      finish(c.result == analysis::Verdict::kPass  ? kExitOk
             : c.result == analysis::Verdict::kFail ? kExitRunFailed
                                                    : kExitNotChecked);
    } catch (const std::invalid_argument& e) {
      std::cerr << "error: " << e.what() << "\n";
      finish(kExitInvalidInput);
    }
  });
}

}  // namespace hydrosteer::cli
