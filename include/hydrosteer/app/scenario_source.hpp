#pragma once
/// \file
/// The scenario a pipeline runs, as `simulate`, `check gains` and the Python module name it: a
/// file, standard input or a built-in scenario, `--set` overrides, another controller with the
/// paper's gains, and a gains file. Resolved once, by the one loader (io/config.hpp), so every
/// error is the loader's io::InputError with file:line:column.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::app {

struct ScenarioSource {
  /// A file, "-" (standard input) or a built-in name; empty: the pipeline's default.
  std::string config;
  std::vector<io::ScenarioOverride> overrides;  ///< `--set`, applied in order
  /// Empty: the scenario's controller; else this type with the paper's published gains
  /// (io::override_controller).
  std::string controller;
  /// A gains JSON (`tune`/`reproduce` write one): the controller of the run's type from it (a
  /// file with one controller: that one, which also sets the type; io::apply_gains_file).
  std::filesystem::path gains_file;
};

struct ResolvedScenario {
  sim::Scenario scenario;
  sim::LoadedInputs inputs;      ///< the CSV samples the loader read
  io::KeyPositions positions;    ///< where each key was written (the budget's refusal names it)
};

/// Loads `source.config` (`default_config` when empty) with the overrides, then replaces the
/// controller and applies the gains file, in that order. Throws io::InputError.
[[nodiscard]] ResolvedScenario resolve(const ScenarioSource& source,
                                       std::string_view default_config);

}  // namespace hydrosteer::app
