// `hydrosteer check gains`: the gain certificate of a controller on a scenario
// (app::check_gains: analysis::certify_gains, the same function the report's certificate table
// comes from). Every line says PASS, FAIL or NOT CHECKED.
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "hydrosteer/app/check_gains.hpp"
#include "hydrosteer/app/simulate.hpp"

namespace hydrosteer::cli {

namespace {
struct CheckGainsOptions {
  app::CheckGainsRequest request;
  std::vector<std::string> sets;
  std::string gains;
  std::vector<double> values = std::vector<double>(app::absmc_do_gain_names().size());
  std::vector<CLI::Option*> given;
  double rate = 0.0;
};
}  // namespace

void register_check_gains(CLI::App& app) {
  CLI::App* check = app.get_subcommand("check");
  auto o = std::make_shared<CheckGainsOptions>();
  app::ScenarioSource& source = o->request.scenario;
  analysis::CertificateOptions& certificate = o->request.certificate;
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
  add_scenario_options(*cmd, source.config, o->sets);
  cmd->add_option("--controller", source.controller,
                  "Replace the scenario's controller by this type with the paper's published "
                  "gains: " + controller_option_help());
  cmd->add_option("--gains", o->gains,
                  "Gains JSON as `tune` and `reproduce` write it (e.g. the tuned gains): the "
                  "controller of the scenario's type from it");
  const auto names = app::absmc_do_gain_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    o->given.push_back(cmd->add_option("--" + std::string(names[i].name), o->values[i],
                                       std::string(names[i].help)));
  }
  cmd->add_option("--campaign", o->request.campaign,
                  "Also the sampled-loop analysis at every rig of this campaign's sample (e.g. "
                  "scenarios/campaigns/realistic_uncertainty.toml): margins' distribution and "
                  "the unstable rigs, stability only");
  CLI::Option* rate = cmd->add_option(
      "--disturbance-rate-bound", o->rate,
      "rho, the bound on |D'| (m/s^4) for the eps condition and the ultimate bound; default: "
      "the 99th percentile of |dD/dt| along a noise-free run of the scenario");
  cmd->add_option("--min-gain-margin-dB", certificate.min_gain_margin_dB,
                  "Gain margin the sampled loop must have")
      ->capture_default_str();
  cmd->add_option("--min-delay-margin-periods", certificate.min_delay_margin_periods,
                  "Added delay (whole control periods) the sampled loop must tolerate")
      ->capture_default_str()
      ->check(CLI::Range(0, 20));
  cmd->add_option("--export-model", o->request.export_model_dir,
                  "Write the linearised loop at the operating point with the smallest gain "
                  "margin as DIR/linearised_loop.mat and .json (A, B, C, D, Ts, names; "
                  "docs/frequency-response.md)");
  cmd->add_option("--operating-points", certificate.sampled.operating_points,
                  "Instants of the noise-free run at which the loop is linearised")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->footer(fmt::format(
      "Exit codes: {} every condition checked passed (the assumptions listed stay NOT CHECKED); "
      "{} a condition failed; {} invalid input; {} internal error; {} none failed but a "
      "condition could not be checked.",
      app::exit_status(ExitCode::kOk), app::exit_status(ExitCode::kRunFailed),
      app::exit_status(ExitCode::kInvalidInput), app::exit_status(ExitCode::kInternalError),
      app::exit_status(ExitCode::kNotChecked)));
  cmd->callback([o, rate] {
    for (std::size_t i = 0; i < o->given.size(); ++i) {
      if (o->given[i]->count() > 0) {
        o->request.absmc_do_gains.emplace_back(std::string(app::absmc_do_gain_names()[i].name),
                                               o->values[i]);
      }
    }
    if (rate->count() > 0) o->request.certificate.disturbance_rate_bound_m_per_s4 = o->rate;
    o->request.scenario.gains_file = o->gains;
    const app::CheckGainsResult result = call_pipeline([&] {
      o->request.scenario.overrides = parse_overrides(o->sets);
      return app::check_gains(o->request);
    });
    std::cout << result.certificate.text;
    for (const auto& f : result.files) std::cout << "wrote " << f.string() << "\n";
    finish(result.code);
  });
}

}  // namespace hydrosteer::cli
