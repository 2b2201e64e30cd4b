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

/// The built-in scenarios: "nominal" (the paper's rig with every default: the proportional test
/// loop on a 20 mm, 1 Hz sine), "open_loop" (a 1 V, 1 Hz sine voltage into the valve, no
/// controller: a system-identification run), and the paper's experiments 4.2.1-4.2.3 by their
/// names (analysis::paper_scenario, as scenarios/paper_*.toml; 4.2.4 reads a CSV and is a file
/// only), and the same three on the realistic rig (analysis::realistic_scenario, as
/// scenarios/realistic_*.toml). `simulate` without --config runs "paper_4_2_1_no_disturbance".
[[nodiscard]] std::vector<std::string_view> builtin_scenario_names();
/// Throws InputError for an unknown name (listing the valid ones).
[[nodiscard]] sim::Scenario builtin_scenario(std::string_view name);

/// An existing file is loaded; "-" reads the scenario from standard input (named `<stdin>` in
/// messages, relative CSV paths against the working directory); otherwise `file_or_name` must
/// be a built-in scenario name (whose `positions` know only its name).
[[nodiscard]] sim::Scenario resolve_scenario(const std::string& file_or_name,
                                             sim::LoadedInputs* inputs = nullptr,
                                             KeyPositions* positions = nullptr);

/// The name `resolve_scenario` reads standard input for (`--config -`), and its source name.
inline constexpr std::string_view kStdinScenario = "-";
inline constexpr std::string_view kStdinSourceName = "<stdin>";

/// One override of a scenario key, as `--set plant.load.mass_kg=120` gives it. The value is
/// TOML value text (`120`, `"pid"`, `[1.0, 2.0]`, `{ kind = "sine" }`); text that is not a TOML
/// value is taken as a string, so `--set reference.kind=sine` needs no quotes. The key is a
/// dotted TOML key; tables it names that the document lacks are created, as a file could
/// write them. The override is applied to the parsed document before the one table loader runs,
/// so an unknown key, a wrong type or a value out of bounds gives the file's message, placed at
/// `origin` instead of file:line:column.
struct ScenarioOverride {
  std::string key;         ///< dotted: "plant.load.mass_kg"
  std::string value_text;  ///< TOML value text, or a bare string
  std::string origin;      ///< names it in messages: "--set plant.load.mass_kg=120"
};

/// Splits "KEY=VALUE" (the text of one --set) at its first '='; `option` names the option in
/// `origin` and in the error. Throws InputError for text without a key or without '='.
[[nodiscard]] ScenarioOverride parse_override(std::string_view assignment,
                                              std::string_view option = "--set");

/// resolve_scenario, then `overrides` applied in order (a later one wins) before validation.
/// Without overrides this is exactly resolve_scenario; with them a built-in scenario is first
/// written as its TOML document (scenario_to_toml's tables), so file and built-in take
/// overrides alike.
[[nodiscard]] sim::Scenario resolve_scenario(const std::string& file_or_name,
                                             const std::vector<ScenarioOverride>& overrides,
                                             sim::LoadedInputs* inputs = nullptr,
                                             KeyPositions* positions = nullptr);


/// Replaces the controller by alternative `type_name` with the paper's published gains
/// (analysis::paper_gains: PID, ABC, ABSMC-DO; the proportional loop, which the paper does not
/// use, with its defaults) and makes the run closed loop; throws InputError listing the known
/// types if there is none of that name, placed at `origin`: what the caller wrote (the CLI's
/// "--controller", Python's "controller").
void override_controller(sim::Scenario& scenario, std::string_view type_name,
                         std::string_view origin = "--controller");

}  // namespace hydrosteer::io
