#pragma once
/// \file
/// The identification pipelines (docs/identification.md): `identify` (a rig log and a rig file
/// to a model of the rig, with intervals and findings), `identify validate` (a model replayed
/// on another log, with the fit per signal). One function each, a request and a result, no
/// printing. Invalid input (the rig file, the log, an --out that cannot take the outputs) is
/// thrown as io::InputError or io::OutputError before anything is written; the outputs are
/// written as one set (all or none).

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "hydrosteer/app/exit_code.hpp"
#include "hydrosteer/app/python_script.hpp"
#include "hydrosteer/identify/estimator.hpp"
#include "hydrosteer/identify/excitation.hpp"
#include "hydrosteer/io/config.hpp"

namespace hydrosteer::app {

/// What `identify` writes into --out.
inline constexpr std::string_view kIdentifiedScenarioFile = "identified.toml";
inline constexpr std::string_view kIdentificationFile = "identification.json";
inline constexpr std::string_view kFitDataFile = "fit.csv";  ///< what fit.png/.svg draw
/// What `identify validate` writes.
inline constexpr std::string_view kValidationFile = "validation.json";
inline constexpr std::string_view kValidationDataFile = "validation.csv";

/// `--free KEY` or `--free KEY=LO:HI` as the override of the rig file's [identify.free] it
/// stands for (`identify.free.KEY = []` or `= [LO, HI]`). Throws io::InputError for text that
/// is neither.
[[nodiscard]] io::ScenarioOverride free_override(std::string_view text);

/// The one rule of identify's and validate's memory, bytes a row of their log holds beyond its
/// values (io::read_experiment_log counts those, 8 bytes a kept column and 4, and this with them
/// against the budget, so a log that cannot fit is refused from its size before it is read,
/// docs/identification.md "Long logs"): the replay's reference as the simulator takes it (the
/// samples, their copy in the scenario and the table of r and its three derivatives: 7 x 8),
/// its command, position and pressures (4 x 8), the fits' two difference signals (2 x 8), and
/// the text of fit.csv / validation.csv (kFitCsvColumns values of at most kMaxFitCsvValueChars
/// characters and a separator each).
inline constexpr double kFitCsvColumns = 10.0;
inline constexpr double kMaxFitCsvValueChars = 17.0;  ///< "{:.10g}": -1.234567891e-100
inline constexpr double kLogDerivedBytesPerRow =
    7.0 * 8.0 + 4.0 * 8.0 + 2.0 * 8.0 + kFitCsvColumns * (kMaxFitCsvValueChars + 1.0);

struct IdentifyRequest {
  std::filesystem::path log;       ///< the rig's log (CSV)
  std::string rig;                 ///< the rig file: a scenario with an [identify] table
  std::filesystem::path out_dir;   ///< created if missing
  /// --set and --free (free_override), applied to the rig file in order.
  std::vector<io::ScenarioOverride> overrides;
  identify::EstimatorSettings settings;
  /// Memory the log's values may take (0: the trace memory budget).
  double log_memory_budget_bytes = 0.0;
  bool figures = true;     ///< draw fit.png and fit.svg (python/plot_identification.py)
  PythonScripts scripts;   ///< where plot_identification.py is and what runs it
};

struct IdentifyResult {
  /// kRunFailed: nothing to identify (a finding says why); the figure script's failure
  /// (app::script_exit_code; the data are written).
  ExitCode exit_code = ExitCode::kOk;
  std::string text;                    ///< what to print: estimates, fits, files
  std::vector<std::string> warnings;   ///< the findings, one line each ("warning: ...")
  std::string document;                ///< identification.json's content
  std::vector<std::filesystem::path> files;
};

/// Throws io::InputError / io::OutputError (nothing written) for invalid input.
[[nodiscard]] IdentifyResult identify(const IdentifyRequest& request);

struct ValidateRequest {
  std::string model;               ///< an identified.toml (any scenario with [identify])
  std::filesystem::path log;       ///< another log of the rig
  std::filesystem::path out_dir;
  std::vector<io::ScenarioOverride> overrides;
  double log_memory_budget_bytes = 0.0;
  bool figures = true;     ///< draw validation.png and .svg (python/plot_identification.py)
  PythonScripts scripts;
};

struct ValidateResult {
  ExitCode exit_code = ExitCode::kOk;  ///< kRunFailed: the replay diverged; or the figure's failure
  std::string text;
  std::vector<identify::SignalFit> fits;
  std::vector<std::string> warnings;   ///< "warning: ..." lines (a replay that diverged)
  std::string document;                ///< validation.json's content
  std::vector<std::filesystem::path> files;
};

/// Throws io::InputError / io::OutputError (nothing written) for invalid input.
[[nodiscard]] ValidateResult validate_model(const ValidateRequest& request);

struct ExciteRequest {
  std::string rig;                 ///< the rig file (with [controller] and [identify])
  std::filesystem::path out;       ///< FILE.toml; its reference goes to FILE.reference.csv
  std::vector<io::ScenarioOverride> overrides;
  identify::ExcitationSettings settings;
};

struct ExciteResult {
  ExitCode exit_code = ExitCode::kOk;
  std::string text;
  identify::ExcitationDesign design;
  std::vector<std::string> warnings;
  std::vector<std::filesystem::path> files;
};

/// Designs an identification experiment for the rig (identify/excitation.hpp) and writes it as
/// a scenario that `hydrosteer run` (or `simulate`) executes: the rig file with the multisine
/// as its reference (a CSV profile beside it), the experiment's duration, and an [identify]
/// table that reads the run's trace.csv as it is (hydrosteer's column names, gauge pressures,
/// identify.duration_s the experiment's, so a run cut short is refused). Throws io::InputError
/// / io::OutputError (nothing written).
[[nodiscard]] ExciteResult excite(const ExciteRequest& request);

}  // namespace hydrosteer::app
