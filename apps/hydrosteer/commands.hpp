#pragma once
// The subcommands of the hydrosteer CLI. Each lives in its own cmd_<name>.cpp and registers
// itself on the app; main.cpp only calls the register functions.
//
// Convention for every subcommand: print results to stdout and problems to stderr, and end by
// `throw CLI::RuntimeError(code)` for a non-zero exit code (main turns it into the process's
// exit status). Codes (documented in docs/cli.md):

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "hydrosteer/io/config.hpp"

namespace hydrosteer::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;     ///< the run diverged / check found it infeasible
inline constexpr int kExitInvalidInput = 2;  ///< bad arguments, config or data: nothing written
inline constexpr int kExitInternalError = 3;  ///< an unexpected exception: nothing written

/// Text for the subcommands' --help footers.
inline constexpr const char* kExitCodeHelp =
    "Exit codes: 0 ok; 1 the run failed (diverged or non-finite state: outputs are written, "
    "summary.json says why) or, for check, the reference is infeasible; 2 invalid input "
    "(arguments, config, CSV): nothing is written; 3 internal error (unexpected exception): "
    "nothing is written.";

/// Ends a subcommand's callback with `code` (no-op for 0).
inline void finish(int code) {
  if (code != kExitOk) throw CLI::RuntimeError(code);
}

/// Adds the scenario options every scenario-taking command shares: `--config FILE|NAME|-`
/// and the repeatable `--set KEY=VALUE` (io::ScenarioOverride; docs/cli.md).
void add_scenario_options(CLI::App& cmd, std::string& config, std::vector<std::string>& sets);
/// The --set texts as overrides (io::parse_override); throws io::InputError.
[[nodiscard]] std::vector<io::ScenarioOverride> parse_overrides(
    const std::vector<std::string>& sets);

void register_simulate(CLI::App& app);
/// Registers `check` (feasibility); other files add sub-subcommands to it, e.g. `check gains`,
/// via app.get_subcommand("check"), so register_check must come first.
void register_check(CLI::App& app);
void register_check_gains(CLI::App& app);  // cmd_check_gains.cpp (control): `check gains`
void register_params(CLI::App& app);
void register_tune(CLI::App& app);       // cmd_tune.cpp (experiments)
void register_reproduce(CLI::App& app);  // cmd_reproduce.cpp (experiments)
void register_keygen(CLI::App& app);     // cmd_keygen.cpp (rt: the HIL link's key)
void register_plant_server(CLI::App& app);  // cmd_plant_server.cpp (rt: the HIL plant)
void register_run(CLI::App& app);        // cmd_run.cpp (real-time runtime)
void register_ctl(CLI::App& app);        // cmd_ctl.cpp (control socket client)
void register_plot(CLI::App& app);       // cmd_plot.cpp (figure of one run)
void register_compare(CLI::App& app);    // cmd_plot.cpp (table and figure of several runs)
/// Registers `campaign` (cmd_campaign.cpp); `campaign report` and `campaign replay` add
/// themselves to it via app.get_subcommand("campaign"), so register_campaign comes first.
void register_campaign(CLI::App& app);
void register_campaign_report(CLI::App& app);  // cmd_campaign_report.cpp: `campaign report`
void register_identify(CLI::App& app);  // cmd_identify.cpp: `identify`, `identify validate`
void register_excite(CLI::App& app);    // cmd_excite.cpp: an identification experiment

}  // namespace hydrosteer::cli
