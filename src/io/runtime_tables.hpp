#pragma once
// Private to the io layer: the scenario document loader (config.cpp) and the runtime's tables
// (runtime_config.cpp) read from one parsed TOML root.

#include <filesystem>

#include <toml++/toml.h>

#include "hydrosteer/io/runtime_config.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "load_context.hpp"

namespace hydrosteer::io::detail {

/// The scenario part of a document (every table but the runtime's is read here).
[[nodiscard]] sim::Scenario load_scenario_document(const toml::table& root, LoadContext& ctx,
                                                   const std::filesystem::path& base_dir,
                                                   sim::LoadedInputs& inputs);

/// [runtime], [supervisor] and [faults.NAME] of a document, validated (cross-field rules use
/// the scenario, e.g. the envelope against the stroke).
[[nodiscard]] RuntimeConfig load_runtime_tables(const toml::table& root, LoadContext& ctx,
                                                const sim::Scenario& scenario);

}  // namespace hydrosteer::io::detail
