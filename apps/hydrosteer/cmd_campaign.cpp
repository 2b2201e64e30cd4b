// `hydrosteer campaign`: Monte Carlo, sweeps and Latin hypercubes over a base scenario, stored
// in DIR/campaign.sqlite (docs/campaigns.md). Its sub-subcommands (`replay`, `report`) register
// themselves on the subcommand this file creates, as `check gains` does on `check`.

#include "commands.hpp"

namespace hydrosteer::cli {

void register_campaign(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "campaign", "Run a campaign of many runs (Monte Carlo, grid, Latin hypercube) into a "
                  "SQLite database; `campaign replay` and `campaign report` read it back");
  cmd->footer(kExitCodeHelp);
  cmd->require_subcommand(0, 1);
}

}  // namespace hydrosteer::cli
