#pragma once
// The subcommands of the hydrosteer CLI. Each lives in its own cmd_<name>.cpp and registers
// itself on the app; main.cpp only calls the register functions. A subcommand parses its
// arguments into a pipeline's request (hydrosteer/app/), calls the pipeline and prints its
// result: the work is the library's, so the Python module does the same (docs/python.md).
//
// Convention for every subcommand: print results to stdout and problems to stderr, and end
// with finish(code) for a code other than kOk (main turns it into the process's exit status,
// app::exit_status: the codes of app::ExitCode, documented in docs/cli.md).

#include <exception>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "hydrosteer/app/exit_code.hpp"
#include "hydrosteer/io/config.hpp"

namespace hydrosteer::cli {

using app::ExitCode;

/// Ends a subcommand's callback with `code` (no-op for kOk).
inline void finish(ExitCode code) {
  if (code != ExitCode::kOk) throw CLI::RuntimeError(app::exit_status(code));
}

/// Calls a pipeline and returns its result. An exception it lets through is printed, "error: "
/// (or `prefix`) for invalid input and "internal error: " for anything else, and ends the
/// subcommand with its code (app::exit_code_for).
template <class Call>
auto call_pipeline(Call&& call, std::string_view prefix = "error: ") -> decltype(call()) {
  try {
    return call();
  } catch (const std::exception& e) {
    const ExitCode code = app::exit_code_for(e);
    std::cerr << (code == ExitCode::kInvalidInput ? prefix : "internal error: ") << e.what()
              << "\n";
    throw CLI::RuntimeError(app::exit_status(code));
  }
}

/// The check of a count or index option (a run index, --runs, --batch): digits only, in
/// [low, high]. CLI11 alone reads "-1" into a std::size_t as 18446744073709551615 and calls
/// "abc" "not in range"; this names what was written and what would be valid.
inline CLI::Validator whole_number(unsigned long long low, unsigned long long high) {
  return CLI::Validator(
      [low, high](std::string& text) -> std::string {
        const auto range = std::to_string(low) + " to " + std::to_string(high);
        const bool digits = !text.empty() && text.size() <= 20 &&
                            text.find_first_not_of("0123456789") == std::string::npos;
        if (!digits) return "'" + text + "' is not a whole number; valid: " + range;
        if (text.size() == 20 && text > "18446744073709551615") {
          return text + " is too large; valid: " + range;
        }
        const unsigned long long value = std::stoull(text);
        if (value < low || value > high) return text + " is outside " + range;
        return {};
      },
      "INT in [" + std::to_string(low) + " - " + std::to_string(high) + "]");
}

/// When argv's first word is not an option and names no subcommand of `app`, the error that
/// says so ("unknown subcommand 'simulat'; did you mean 'simulate'?"); empty otherwise. CLI11
/// alone takes the word for an extra argument and says "A subcommand is required".
std::string unknown_subcommand(const CLI::App& app, int argc, const char* const* argv);

/// Adds the scenario options every scenario-taking command shares: `--config FILE|NAME|-`
/// and the repeatable `--set KEY=VALUE` (io::ScenarioOverride; docs/cli.md).
void add_scenario_options(CLI::App& cmd, std::string& config, std::vector<std::string>& sets);
/// The --set texts as overrides (io::parse_override); throws io::InputError.
[[nodiscard]] std::vector<io::ScenarioOverride> parse_overrides(
    const std::vector<std::string>& sets);
/// `--controller`'s help: the type names (control::controller_type_names).
[[nodiscard]] std::string controller_option_help();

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
void register_freqresp(CLI::App& app);   // cmd_freqresp.cpp (frequency and step response)
/// Registers `campaign` (cmd_campaign.cpp); `campaign report` and `campaign replay` add
/// themselves to it via app.get_subcommand("campaign"), so register_campaign comes first.
void register_campaign(CLI::App& app);
void register_campaign_replay(CLI::App& app);  // cmd_campaign_replay.cpp: `campaign replay`
void register_campaign_report(CLI::App& app);  // cmd_campaign_report.cpp: `campaign report`
void register_identify(CLI::App& app);  // cmd_identify.cpp: `identify`, `identify validate`
void register_excite(CLI::App& app);    // cmd_excite.cpp: an identification experiment

}  // namespace hydrosteer::cli
