#pragma once
/// \file
/// The `hydrosteer simulate` pipeline as one function (the CLI parses the arguments and prints
/// the result): check the output directory, resolve the scenario (file, "-" for stdin,
/// built-in name, or kDefaultSimulateScenario) with its `--set` overrides, a controller
/// override and a gains file, check the run's budget (refused when it does not fit) and the
/// reference's feasibility (a warning: the run goes on), run, write the selected traces and
/// summary.json into the output directory, and name the run's warnings (io::run_warnings).
/// Input errors are found before anything is created.

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "hydrosteer/analysis/experiment.hpp"
#include "hydrosteer/analysis/preflight.hpp"
#include "hydrosteer/app/exit_code.hpp"
#include "hydrosteer/app/scenario_source.hpp"
#include "hydrosteer/io/trace_writers.hpp"

namespace hydrosteer::app {

/// What `simulate` runs without --config: the paper's main result, ABSMC-DO on the nominal
/// rig without disturbance (Section 4.2.1) with the reproduction's feasible reference.
inline constexpr std::string_view kDefaultSimulateScenario = "paper_4_2_1_no_disturbance";

/// Called with warning text (lines starting "warning: ") as soon as it is known.
using WarningCallback = std::function<void(const std::string&)>;

struct SimulateRequest {
  ScenarioSource scenario;        ///< config empty: kDefaultSimulateScenario
  std::filesystem::path out_dir;  ///< created if missing
  io::MatVersion mat_version = io::MatVersion::kV5;
  io::TraceFormat traces = io::TraceFormat::kMat;  ///< summary.json is always written
  /// The reference's feasibility before the run, the other warnings after it; may be empty.
  WarningCallback warn = {};
};

/// One run as `simulate` makes it, before any file: the scenario as run, what was known
/// before it, its outcome with the trace, and the feasibility warning.
struct SimulatedRun {
  sim::Scenario scenario;
  analysis::Preflight preflight;
  analysis::RunOutcome outcome;
  std::string warnings;  ///< the infeasible reference's warning (feasibility_warning), or ""
};

struct SimulateResult {
  ExitCode code = ExitCode::kOk;  ///< kOk, or kRunFailed for a run that failed (files written)
  SimulatedRun run;
  std::vector<std::filesystem::path> files;  ///< what was written, summary.json last
  std::string warnings;  ///< every warning (also handed to SimulateRequest::warn)
};

struct SimulateRunOptions {
  /// false: no trace kept (`simulate --trace none`: nothing written needs it; the metrics and
  /// the sample count are the same).
  bool record_trace = true;
  /// true: the run goes on a second thread once the budget fits, while this one assesses the
  /// reference's feasibility (the longer scan of the two); the results are the same bytes, the
  /// wall time is the longer of the two instead of their sum. `simulate` does this; a batch
  /// that keeps every core busy already (Python's run_batch) does not.
  bool concurrent_feasibility = false;
};

/// The budget refused (io::InputError naming the key), the feasibility warned through `warn`
/// (before the run's result is known), the run (never throws for a run that fails: its status
/// says so). One assembly serves the preflight and the run.
[[nodiscard]] SimulatedRun simulate_run(const ResolvedScenario& resolved,
                                        const WarningCallback& warn = {},
                                        const SimulateRunOptions& options = {});

/// The whole pipeline. Throws io::InputError for invalid input and io::OutputError for an
/// output that cannot be written; in both cases nothing is written.
[[nodiscard]] SimulateResult simulate(const SimulateRequest& request);

/// The lines `simulate` prints: scenario, run, samples, tracking and command metrics, the
/// files written.
[[nodiscard]] std::string simulate_text(const SimulateResult& result);

}  // namespace hydrosteer::app
