#pragma once
// Private to the io layer: the scenario document loader (config.cpp) and the runtime's tables
// (runtime_config.cpp) read from one parsed TOML root.

#include <filesystem>

#include <toml++/toml.h>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/runtime_config.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "load_context.hpp"

namespace hydrosteer::io::detail {

/// A scenario document before loading: the parsed root (overrides applied), the name errors
/// give it, and the directory its relative CSV paths are read against.
struct ScenarioDocument {
  toml::table root;
  std::string source;
  std::filesystem::path base_dir;
};

/// A file, "-" (stdin) or a built-in name (written as its TOML tables), parsed, with
/// `overrides` applied. Throws InputError (a missing file, a syntax error, a bad override).
[[nodiscard]] ScenarioDocument read_scenario_document(
    const std::string& file_or_name, const std::vector<ScenarioOverride>& overrides);

/// The tables a scenario is written as (scenario_toml.cpp; scenario_to_toml prints them).
[[nodiscard]] toml::table scenario_to_table(const sim::Scenario& scenario);

/// The scenario part of a document (every table but the runtime's is read here).
[[nodiscard]] sim::Scenario load_scenario_document(const toml::table& root, LoadContext& ctx,
                                                   const std::filesystem::path& base_dir,
                                                   sim::LoadedInputs& inputs);

/// [runtime], [supervisor] and [faults.NAME] of a document, validated (cross-field rules use
/// the scenario, e.g. the envelope against the stroke).
[[nodiscard]] RuntimeConfig load_runtime_tables(const toml::table& root, LoadContext& ctx,
                                                const sim::Scenario& scenario);

}  // namespace hydrosteer::io::detail
