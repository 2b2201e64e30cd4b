// The scenario options shared by simulate, check and run: --config, --set, --controller's help;
// and the check of the subcommand's name main() makes before parsing.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "commands.hpp"
#include "hydrosteer/io/name_suggestion.hpp"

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

std::string unknown_subcommand(const CLI::App& app, int argc, const char* const* argv) {
  if (argc < 2 || argv[1][0] == '-' || argv[1][0] == '\0') return {};
  const std::string_view word = argv[1];
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->check_name(std::string(word))) return {};
    names.push_back(sub->get_name());
  }
  const std::vector<std::string_view> candidates(names.begin(), names.end());
  const std::string near = io::nearest_name(word, candidates);
  return near.empty()
             ? fmt::format("error: unknown subcommand '{}'; valid: {} (hydrosteer --help)", word,
                           fmt::join(names, ", "))
             : fmt::format("error: unknown subcommand '{}'; did you mean '{}'? (hydrosteer "
                           "--help lists them all)",
                           word, near);
}

std::string controller_option_help() {
  return fmt::format("{}", fmt::join(control::controller_type_names(), ", "));
}

std::vector<io::ScenarioOverride> parse_overrides(const std::vector<std::string>& sets) {
  std::vector<io::ScenarioOverride> overrides;
  overrides.reserve(sets.size());
  for (const auto& text : sets) overrides.push_back(io::parse_override(text));
  return overrides;
}

}  // namespace hydrosteer::cli
