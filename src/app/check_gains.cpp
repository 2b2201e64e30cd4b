#include "hydrosteer/app/check_gains.hpp"

#include "hydrosteer/campaign/config.hpp"
#include "hydrosteer/campaign/runner.hpp"

#include <array>
#include <stdexcept>
#include <variant>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/linearised_loop.hpp"
#include "hydrosteer/io/frequency_response_writers.hpp"
#include "hydrosteer/io/run_outputs.hpp"
#include "hydrosteer/app/simulate.hpp"

namespace hydrosteer::app {

namespace {

using G = control::AbsmcDoGains;
constexpr std::array<AbsmcDoGainName, 10> kGainNames{{
    {"k1", &G::k1_per_s, "ABSMC-DO k1, 1/s"},
    {"k2", &G::k2_per_s, "ABSMC-DO k2, 1/s"},
    {"k3", &G::k3_per_s, "ABSMC-DO k3, 1/s"},
    {"eps", &G::switching_gain_m_per_s3, "ABSMC-DO switching gain eps, m/s^3"},
    {"c1", &G::c1_per_s2, "ABSMC-DO c1, 1/s^2"},
    {"c2", &G::c2_per_s, "ABSMC-DO c2, 1/s"},
    {"beta1", &G::beta1_per_s, "ESO beta1, 1/s"},
    {"beta2", &G::beta2, "ESO beta2"},
    {"a", &G::fal_exponent, "fal exponent a"},
    {"delta", &G::fal_linear_width_m_per_s2, "fal linear width delta, m/s^2"},
}};

}  // namespace

std::span<const AbsmcDoGainName> absmc_do_gain_names() noexcept { return kGainNames; }

CheckGainsResult check_gains(const CheckGainsRequest& request) {
  ResolvedScenario resolved = resolve(request.scenario, kDefaultSimulateScenario);
  sim::Scenario& scenario = resolved.scenario;
  const ScenarioSource& source = request.scenario;
  std::string origin = "the scenario's gains";
  if (!source.gains_file.empty()) {
    origin = "from " + source.gains_file.string();
  } else if (!source.controller.empty() || source.config.empty()) {
    origin = "the paper's gains";
  }
  if (scenario.open_loop) {
    throw io::InputError({}, "",
                         "the scenario is open loop: there is no controller to certify (choose "
                         "one with --controller)");
  }
  for (const auto& [name, value] : request.absmc_do_gains) {
    const AbsmcDoGainName* row = nullptr;
    for (const auto& r : kGainNames) row = r.name == name ? &r : row;
    auto* gains = std::get_if<control::AbsmcDoGains>(&scenario.controller);
    if (row == nullptr || gains == nullptr) {
      throw io::InputError({}, "",
                           row == nullptr
                               ? "'" + name + "' is not an ABSMC-DO gain"
                               : "--" + name +
                                     " sets an ABSMC-DO gain, but the controller is not absmc-do");
    }
    gains->*(row->member) = value;
  }
  if (!request.absmc_do_gains.empty()) origin += ", with command-line overrides";
  const bool exporting = !request.export_model_dir.empty();
  if (exporting) {  // before any work
    io::check_output_directory(request.export_model_dir,
                               {"linearised_loop.mat", "linearised_loop.json"});
  }
  analysis::CertificateOptions options = request.certificate;
  options.sampled.keep_jacobians = options.sampled.keep_jacobians || exporting;
  CheckGainsResult result;
  try {
    const analysis::Experiment experiment = analysis::make_experiment(scenario, resolved.inputs);
    result.certificate = analysis::certify_gains(experiment, scenario.controller, origin, options);
  } catch (const std::invalid_argument& e) {
    throw io::InputError({}, "", e.what());  // gains outside their bounds, a negative rho
  }
  if (exporting) {
    const analysis::LinearisedLoop loop = analysis::worst_margin_loop(result.certificate.sampled);
    if (!loop.linearised) throw io::InputError({}, "", "--export-model: " + loop.not_linearised_reason);
    result.files = io::write_output_set(
        request.export_model_dir,
        {{"linearised_loop.mat",
          [&](const std::filesystem::path& f) { io::write_linearised_loop_mat(f, loop); }},
         io::text_output("linearised_loop.json", io::linearised_loop_json(loop))});
  }
  result.code = result.certificate.result == analysis::Verdict::kPass   ? ExitCode::kOk
                : result.certificate.result == analysis::Verdict::kFail ? ExitCode::kRunFailed
                                                                       : ExitCode::kNotChecked;
  if (!request.campaign.empty()) {
    // The same controller at every rig of the campaign's sample (its plant, sensors, latency).
    const campaign::Campaign c = campaign::load_campaign(request.campaign);
    const campaign::CampaignRunner runner(c);
    std::vector<analysis::Experiment> rigs;
    rigs.reserve(c.plan.sample_count());
    for (std::size_t i = 0; i < c.plan.sample_count(); ++i)
      rigs.push_back(runner.sample_experiment(i));
    try {
      result.over_sample =
          analysis::analyse_over_sample(rigs, scenario.controller, request.certificate.sampled);
    } catch (const std::invalid_argument& e) {
      throw io::InputError({}, "", e.what());
    }
    result.certificate.text += "\n" + result.over_sample->text;
    if (!result.over_sample->unstable_rigs.empty()) result.code = ExitCode::kRunFailed;
  }
  return result;
}

}  // namespace hydrosteer::app
