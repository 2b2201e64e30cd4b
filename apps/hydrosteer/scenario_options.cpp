// The scenario options shared by simulate, check and run: --config, --set, --controller's help.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "commands.hpp"

namespace hydrosteer::cli {

void add_scenario_options(CLI::App& cmd, std::string& config, std::vector<std::string>& sets) {
  cmd.add_option("--config", config,
                 fmt::format("Scenario TOML file (docs/configuration.md), - for standard input, "
                             "or a built-in name ({})",
                             fmt::join(io::builtin_scenario_names(), ", ")));
  cmd.add_option("--set", sets,
                 "KEY=VALUE: set one scenario key (dotted, e.g. plant.load.mass_kg=120; the "
                 "value is TOML, a bare word is a string), validated as in a file; repeatable, "
                 "later wins")
      ->take_all()
      ->allow_extra_args(false);
}

std::string controller_option_help() {
  return fmt::format("{}", fmt::join(io::controller_type_names(), ", "));
}

std::vector<io::ScenarioOverride> parse_overrides(const std::vector<std::string>& sets) {
  std::vector<io::ScenarioOverride> overrides;
  overrides.reserve(sets.size());
  for (const auto& text : sets) overrides.push_back(io::parse_override(text));
  return overrides;
}

}  // namespace hydrosteer::cli
