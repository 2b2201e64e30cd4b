// `hydrosteer check`: is the reference feasible for the plant? (app::check: plant capability
// and the reference's demand, before any run.) Sub-subcommands (e.g. `check gains`) are
// registered by their own files.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "hydrosteer/app/check.hpp"

namespace hydrosteer::cli {

void register_check(CLI::App& app) {
  auto request = std::make_shared<app::CheckRequest>();
  auto sets = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand(
      "check",
      "Feasibility of a reference for the plant, before any run: plant capability (valve "
      "flow, speed, force, hydraulic natural frequency, 1 Hz amplitude limit, stroke) and the "
      "reference's peak demands. Without --config: the built-in paper rig and the paper's "
      "0.1 m, 1 Hz sine reference.");
  add_scenario_options(*cmd, request->config, *sets);  // checks its plant, reference, disturbance
  cmd->require_subcommand(0, 1);
  cmd->footer(app::exit_code_help());
  cmd->callback([cmd, request, sets] {
    if (!cmd->get_subcommands().empty()) return;  // a sub-subcommand (e.g. gains) ran instead
    const app::CheckResult result = call_pipeline([&] {
      request->overrides = parse_overrides(*sets);
      return app::check(*request);
    });
    std::cout << app::check_text(result);
    finish(result.code);
  });
}

}  // namespace hydrosteer::cli
