#pragma once
/// \file
/// The whole `hydrosteer simulate` pipeline as one function (the CLI only parses arguments):
/// check the output directory, resolve the scenario (file, "-" for stdin, built-in name, or
/// kDefaultSimulateScenario) with its `--set` overrides, apply a controller override and a
/// gains file, validate, check the run's budget and the reference's feasibility (a warning,
/// the run goes on), run, write the selected traces and summary.json into the output
/// directory, warn about the run (io::run_warnings). Input errors are found before anything is
/// created.

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/trace_writers.hpp"

namespace hydrosteer::app {

/// What `simulate` runs without --config: the paper's main result, ABSMC-DO on the nominal
/// rig without disturbance (Section 4.2.1) with the reproduction's feasible reference.
inline constexpr std::string_view kDefaultSimulateScenario = "paper_4_2_1_no_disturbance";

struct SimulateRequest {
  std::string config;              ///< file, "-" (stdin) or built-in name; empty: the default
  std::filesystem::path out_dir;   ///< created if missing
  std::string controller;          ///< empty: as the scenario says; else its paper gains
  io::MatVersion mat_version = io::MatVersion::kV5;
  /// Called with each warning text (lines starting "warning: ") as soon as it is known (the
  /// reference's feasibility before the run, the others after it); may be empty.
  std::function<void(const std::string&)> warn = {};
  std::vector<io::ScenarioOverride> overrides = {};  ///< --set, applied in order
  /// A gains JSON (`tune`/`reproduce` write one): the controller of the run's type from it
  /// (a file with one controller: that one, which also sets the type). Empty: none.
  std::filesystem::path gains_file = {};
  io::TraceFormat traces = io::TraceFormat::kMat;  ///< summary.json is always written
};

struct SimulateReport {
  int exit_code = 0;  ///< 0 completed, 1 run failed (outputs written), 2 invalid input or
                      ///< unwritable output, 3 unexpected exception (2 and 3: nothing written)
  std::string text;    ///< what to print: a short summary, or the error
  std::string warnings;  ///< every warning (also handed to SimulateRequest::warn), e.g. an
                         ///< infeasible reference
};

/// Never throws for bad input or a failed run: the report says what happened.
[[nodiscard]] SimulateReport simulate(const SimulateRequest& request);

}  // namespace hydrosteer::app
