// `hydrosteer params`: every configuration key with unit, default, admissible values and doc.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/parameter_docs.hpp"
#include "hydrosteer/io/scenario_toml.hpp"

namespace hydrosteer::cli {

void register_params(CLI::App& app) {
  struct Options {
    bool markdown = false;
    bool toml = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "params", "List every configuration parameter: TOML key, SI unit, default, admissible "
                "values and source (generated from the parameter tables).");
  auto* markdown = cmd->add_flag("--markdown", options->markdown,
                                 "Markdown tables (the parameter section of docs/configuration.md)");
  cmd->add_flag("--toml", options->toml,
                "Print the built-in nominal scenario as a complete TOML file instead")
      ->excludes(markdown);
  cmd->footer(app::exit_code_help());
  cmd->callback([options] {
    if (options->toml) {
      std::cout << io::scenario_to_toml(io::builtin_scenario("nominal"));
    } else if (options->markdown) {
      std::cout << io::parameter_markdown();
    } else {
      std::cout << io::parameter_text();
    }
  });
}

}  // namespace hydrosteer::cli
