#pragma once
// The subcommands whose work is drawing (reproduce's report, plot, compare) run a script of
// python/ with Debian's interpreter. How the interpreter and the script are chosen and how the
// script is started is decided here only; where the scripts are is script_path.hpp's rule.
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace hydrosteer::cli {

/// The interpreter and the directory holding the python/*.py scripts.
struct PythonScripts {
  std::string python = "/usr/bin/python3";  ///< needs numpy, scipy and matplotlib
  std::string dir;  ///< empty: the scripts installed with the CLI (script_path.hpp)
};

/// Adds --python and --python-dir to `cmd`, bound to `scripts`.
void add_python_options(CLI::App* cmd, PythonScripts& scripts);

/// Runs `python script args...` (stdout and stderr are the caller's, flushed before) and
/// returns its exit status, or -1 when it could not be started or was killed by a signal.
int run_python_script(const std::string& python, const std::filesystem::path& script,
                      const std::vector<std::string>& args);

/// Runs script `script_name` of `scripts` with `args` for subcommand `command` ("plot",
/// "campaign report") and ends the subcommand with its exit status: the script's own 0 or 2
/// (invalid input, it said why), anything else (it could not start, a signal, a Python
/// traceback's 1) as a failure of the tool (exit 3). A script that is not there is invalid
/// input (exit 2).
void run_script_or_finish(const std::string& command, const std::string& script_name,
                          const PythonScripts& scripts, const std::vector<std::string>& args);

}  // namespace hydrosteer::cli
