#pragma once
// The command-line side of the subcommands that run a python/ script (reproduce's report,
// plot, compare, campaign report): the --python and --python-dir options, and ending a
// subcommand with what its script's exit status means. How a script is found and started is
// app/python_script.hpp's.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "hydrosteer/app/python_script.hpp"

namespace hydrosteer::cli {

/// Adds --python and --python-dir to `cmd`, bound to `scripts`.
void add_python_options(CLI::App* cmd, app::PythonScripts& scripts);

/// Runs script `script_name` of `scripts` with `args` for subcommand `command` ("plot",
/// "compare") and ends the subcommand with what its status means (app::script_exit_code); a
/// script that is not there is invalid input.
void run_script_or_finish(const std::string& command, const std::string& script_name,
                          const app::PythonScripts& scripts, const std::vector<std::string>& args);

/// The message for a script that failed as a tool (neither 0 nor invalid input).
[[nodiscard]] std::string script_failure_text(const std::string& command,
                                              const app::PythonScripts& scripts,
                                              const std::string& script_name, int status);

}  // namespace hydrosteer::cli
