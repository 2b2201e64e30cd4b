#pragma once
/// \file
/// The pipelines whose last step is drawing (reproduce's report, campaign report; the CLI's
/// plot and compare) run a script of python/ with Debian's interpreter. How the interpreter
/// and the script are chosen and how the script is started is decided here only.
///
/// Where the scripts are: at a fixed path relative to the running executable's directory,
/// HYDROSTEER_SCRIPT_DIR_FROM_BIN (CMake computes it from the install layout:
/// "../share/hydrosteer/python" by default).
///   installed:  PREFIX/bin/hydrosteer  ->  PREFIX/share/hydrosteer/python/  (copied there)
///   build tree: BUILD/bin/hydrosteer   ->  BUILD/share/hydrosteer/python/   (a symlink to
///               the source tree's python/, made at configure time, so edits need no rebuild)
/// The executable is found through /proc/self/exe, not argv[0] or the working directory, and
/// no source-tree path is compiled in: an installed CLI can never pick up a checkout's scripts.
/// A program that is not the CLI (the Python module) names the directory explicitly.

#include <filesystem>
#include <string>
#include <vector>

#include "hydrosteer/app/exit_code.hpp"

namespace hydrosteer::app {

/// The interpreter and the directory holding the python/*.py scripts.
struct PythonScripts {
  std::string python = "/usr/bin/python3";  ///< needs numpy, scipy and matplotlib
  std::filesystem::path dir;  ///< empty: the scripts installed with the executable (script_dir)
};

/// <dir of /proc/self/exe>/HYDROSTEER_SCRIPT_DIR_FROM_BIN, normalised; not checked for
/// existence (script_path does that). Throws io::InputError if the executable is not found.
[[nodiscard]] std::filesystem::path script_dir();

/// The path of script `name` (e.g. "make_report.py") in `dir`, or in script_dir() when `dir`
/// is empty. Throws io::InputError naming the path looked at when the file does not exist.
[[nodiscard]] std::filesystem::path script_path(const std::string& name,
                                                const std::filesystem::path& dir = {});

/// Runs `python script args...` (stdout and stderr are the caller's, flushed before) and
/// returns its exit status, or -1 when it could not be started or was killed by a signal.
[[nodiscard]] int run_python_script(const std::string& python, const std::filesystem::path& script,
                                    const std::vector<std::string>& args);

/// What a script's exit status means: its own 0 or kInvalidInput (it said why); anything else
/// (it could not start, a signal, a Python traceback's 1) a failure of the tool
/// (kInternalError).
[[nodiscard]] ExitCode script_exit_code(int status) noexcept;

}  // namespace hydrosteer::app
