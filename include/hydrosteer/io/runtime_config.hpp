#pragma once
/// \file
/// Configuration of `hydrosteer run`: a scenario file (io/config.hpp) that may also hold the
/// runtime's tables [runtime], [supervisor] and [faults.NAME] (io/rt_describe.hpp). The
/// scenario part is loaded exactly as `simulate` loads it, so the same file drives both.
/// Faults may also come from the command line: `--fault KIND[:key=value,...]`, read by the
/// same table loader (same keys, same errors).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/rt_describe.hpp"
#include "hydrosteer/rt/faults.hpp"
#include "hydrosteer/rt/supervisor.hpp"
#include "hydrosteer/sim/assembly.hpp"
#include "hydrosteer/sim/scenario.hpp"

namespace hydrosteer::io {

struct RuntimeConfig {
  sim::Scenario scenario;
  sim::LoadedInputs inputs;  ///< CSV samples the scenario names (read at load)
  RuntimeSettings runtime;
  rt::SupervisorSettings supervisor;
  std::vector<rt::FaultSpec> faults;
};

/// A file, "-" (stdin) or a built-in scenario name (then every runtime table has its defaults),
/// with `overrides` (--set) applied as io::resolve_scenario applies them. Throws
/// io::InputError naming file:line:column (or the override), the key and what would be valid.
[[nodiscard]] RuntimeConfig load_runtime_config(const std::string& file_or_name,
                                                const std::vector<ScenarioOverride>& overrides = {});
/// Same, from TOML text (tests).
[[nodiscard]] RuntimeConfig parse_runtime_config(std::string_view toml_text,
                                                 const std::string& source_name);

/// One `--fault` option, e.g. "sensor_nan:channel=position,start_s=2,duration_s=0.1", as
/// fault `name`. Throws io::InputError (source "--fault").
[[nodiscard]] rt::FaultSpec parse_fault_option(const std::string& option, const std::string& name);

/// Sets [runtime]'s integer `key` (fifo_priority, cpu, ...) from the command line (`option`
/// names it: "--fifo-priority") through its Describe<RuntimeSettings> row: the bounds the loader
/// checks a file's value against, with its words. Throws io::InputError for an unknown key or a
/// value out of bounds; `settings` is unchanged then.
void set_runtime_option(RuntimeSettings& settings, std::string_view key, std::int64_t value,
                        std::string_view option);
/// The same for a choice (overrun_policy): one of its row's names.
void set_runtime_option(RuntimeSettings& settings, std::string_view key, std::string_view value,
                        std::string_view option);

/// The runtime tables as JSON text (for the log header and rt_stats.json).
[[nodiscard]] std::string runtime_settings_json(const RuntimeConfig& config);

}  // namespace hydrosteer::io
