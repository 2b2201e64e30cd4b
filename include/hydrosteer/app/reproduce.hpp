#pragma once
/// \file
/// The `hydrosteer reproduce` pipeline: the paper's Section 4 on the simulated rig, end to end.
/// Tunes the three controllers with equal budgets (or reads a gains file), runs every
/// controller on every experiment and the sensitivity study (analysis/reproduction.hpp),
/// writes the traces, metrics.json, gains_tuned.json and the cutting-load record under the
/// output directory (all or nothing), then draws the figures and report.md with
/// python/make_report.py. docs/experiments.md describes the protocol and the files.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "hydrosteer/analysis/reproduction.hpp"
#include "hydrosteer/app/exit_code.hpp"
#include "hydrosteer/app/python_script.hpp"
#include "hydrosteer/app/tune.hpp"

namespace hydrosteer::app {

struct ReproduceRequest {
  std::filesystem::path out = "out/reproduce";
  std::filesystem::path gains_file;    ///< tuned gains (`tune`'s JSON): skip tuning; empty: tune
  std::filesystem::path cutting_load;  ///< CSV with a force_N column (1 kHz); empty: synthesised
  /// Tuning budget per controller; absent: 300, or 6 with `quick`.
  std::optional<int> evaluations;
  std::uint64_t seed = 1;  ///< seed of the tuning
  int threads = 0;         ///< 0: all cores
  bool quick = false;      ///< smoke test: 2 s runs and the smallest realistic protocol
  bool report = true;      ///< draw the figures and report.md (python/make_report.py)
  PythonScripts scripts;   ///< where make_report.py is and what runs it
  /// The uncertainty set U as a campaign file (issue 24; docs/experiments.md, "Robust control
  /// over U"); empty: the shipped scenarios/campaigns/realistic_uncertainty.toml beside the
  /// scripts' directory (the installed share/hydrosteer/scenarios).
  std::filesystem::path uncertainty;
  bool compare_uncertainty = true;  ///< false: skip the comparison over U
  StageProgress progress = {};  ///< "tuning PID", "runs", "sensitivity", ...
};

struct ReproduceResult {
  /// kOk; kRunFailed when the report script failed (the data are written).
  ExitCode code = ExitCode::kOk;
  analysis::Reproduction reproduction;
  std::size_t failed_runs = 0;  ///< runs that did not complete (metrics.json says which)
  std::filesystem::path metrics;  ///< DIR/metrics.json
  std::filesystem::path report;   ///< DIR/report.md, empty without `report`
  std::filesystem::path report_script;  ///< the script that drew it (for a failure's message)
};

/// Throws io::InputError for invalid input (gains, cutting load, a missing report script:
/// found before any tuning) and io::OutputError when the data cannot be written.
[[nodiscard]] ReproduceResult reproduce(const ReproduceRequest& request);

/// The name of run `run`'s trace files in DIR/traces (without extension):
/// "<scenario>__<controller label, lower case, '_' for '-'>__<gains source>".
[[nodiscard]] std::string trace_stem(const analysis::Reproduction& reproduction,
                                     const analysis::ScenarioRun& run);

/// `reproduce --export-scenarios DIR`: the four paper scenarios, their realistic-rig
/// versions and the base of the uncertainty set U as TOML, and the cutting-load CSV (how scenarios/paper_*.toml and
/// scenarios/realistic_*.toml were made), all or nothing. Throws io::OutputError.
void export_scenarios(const std::filesystem::path& dir);

}  // namespace hydrosteer::app
