#pragma once
/// \file
/// The `hydrosteer check gains` pipeline: the gain certificate of a scenario's controller
/// (analysis::certify_gains, the same function the report's certificate table comes from),
/// optionally with another controller, a gains file and single ABSMC-DO gains replaced.

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hydrosteer/analysis/stability_report.hpp"
#include "hydrosteer/app/exit_code.hpp"
#include "hydrosteer/app/scenario_source.hpp"
#include "hydrosteer/control/absmc_do.hpp"

namespace hydrosteer::app {

/// An ABSMC-DO gain that `check gains` can replace by name (`--k1 250`, Python `k1=250`).
struct AbsmcDoGainName {
  std::string_view name;  ///< "k1", "eps", ...
  double control::AbsmcDoGains::*member;
  std::string_view help;  ///< what it is, with its unit
};

/// The gains, in the order `check gains --help` lists them.
[[nodiscard]] std::span<const AbsmcDoGainName> absmc_do_gain_names() noexcept;

struct CheckGainsRequest {
  ScenarioSource scenario;  ///< config empty: kDefaultSimulateScenario (the paper's ABSMC-DO)
  /// (name, value): single ABSMC-DO gains replaced after the controller and the gains file
  /// (names from absmc_do_gain_names; the controller must be absmc-do).
  std::vector<std::pair<std::string, double>> absmc_do_gains;
  analysis::CertificateOptions certificate;
  /// Also the sampled-loop analysis of the same controller at every rig of this campaign's
  /// sample (e.g. the uncertainty set U): the distribution of the gain and delay margins and
  /// the rigs whose frozen loop is unstable -- a stability statement only. Empty: none.
  std::filesystem::path campaign;
  /// Not empty: the linearised loop at the operating point with the smallest upper gain margin
  /// (analysis::worst_margin_loop) is written there as linearised_loop.mat (v5) and
  /// linearised_loop.json, one all-or-nothing set (docs/frequency-response.md).
  std::filesystem::path export_model_dir;
};

struct CheckGainsResult {
  /// kOk every condition checked passed; kRunFailed a condition failed; kNotChecked none failed
  /// but one could not be checked.
  ExitCode code = ExitCode::kOk;
  analysis::GainCertificate certificate;  ///< its `text` is what the command prints
  /// With a campaign: the analysis over its sample (its text is appended to the certificate's);
  /// a rig whose frozen loop is unstable makes the code kRunFailed.
  std::optional<analysis::SampleStability> over_sample;
  std::vector<std::filesystem::path> files;  ///< export_model_dir's files, as written
};

/// Throws io::InputError for invalid input (an open-loop scenario, a gain name unknown or for
/// another controller, gains outside their bounds, export_model_dir with no linearised loop) and
/// io::OutputError (export_model_dir cannot be written), before anything is written.
[[nodiscard]] CheckGainsResult check_gains(const CheckGainsRequest& request);

}  // namespace hydrosteer::app
