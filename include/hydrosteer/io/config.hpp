#pragma once
/// \file
/// Scenario configuration: TOML files (layout in docs/configuration.md) and the built-in
/// scenarios. Everything is validated here, once: per-field bounds from the Describe<> tables,
/// unknown keys, types, and the cross-field rules (model::validate for the plant). Any problem
/// throws io::InputError naming file:line:column, the key and what would be valid.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "hydrosteer/io/error.hpp"
#include "hydrosteer/model/parameter_table.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::io {

/// Loads and validates a scenario file. Relative CSV paths are resolved against the file's
/// directory (the returned scenario holds the resolved paths). The samples of the CSV files it
/// names are read here, once; `inputs` (if given) receives them for sim::Assembly. `positions`
/// (if given) receives where each key was written, for rules checked later (the run budget).
[[nodiscard]] sim::Scenario load_scenario(const std::filesystem::path& file,
                                          sim::LoadedInputs* inputs = nullptr,
                                          KeyPositions* positions = nullptr);

/// Same, from TOML text; `source_name` appears in error messages, `base_dir` resolves CSV paths.
[[nodiscard]] sim::Scenario parse_scenario(std::string_view toml_text,
                                           const std::string& source_name,
                                           const std::filesystem::path& base_dir = ".",
                                           sim::LoadedInputs* inputs = nullptr,
                                           KeyPositions* positions = nullptr);

/// The built-in scenarios: "nominal" (the paper's rig with every default; what `simulate` runs
/// without --config) and "open_loop" (a 1 V, 1 Hz sine voltage into the valve, no controller:
/// a system-identification run).
[[nodiscard]] std::vector<std::string_view> builtin_scenario_names();
/// Throws InputError for an unknown name (listing the valid ones).
[[nodiscard]] sim::Scenario builtin_scenario(std::string_view name);

/// An existing file is loaded; otherwise `file_or_name` must be a built-in scenario name (whose
/// `positions` know only its name).
[[nodiscard]] sim::Scenario resolve_scenario(const std::string& file_or_name,
                                             sim::LoadedInputs* inputs = nullptr,
                                             KeyPositions* positions = nullptr);


/// Replaces the controller by alternative `type_name` with its default gains and makes the
/// run closed loop; throws InputError listing the known types if there is none of that name.
void override_controller(sim::Scenario& scenario, std::string_view type_name);

/// The controller type names hydrosteer knows (the `type` values of [controller]).
[[nodiscard]] std::vector<std::string_view> controller_type_names();

}  // namespace hydrosteer::io
