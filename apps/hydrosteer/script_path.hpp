#pragma once
// Where the CLI finds its Python scripts (python/*.py: the report, and any other script a
// subcommand runs). One rule for the installed and the build tree: the scripts live at a fixed
// path relative to the executable's own directory, HYDROSTEER_SCRIPT_DIR_FROM_BIN (CMake
// computes it from the install layout: "../share/hydrosteer/python" by default).
//   installed:  <prefix>/bin/hydrosteer  ->  <prefix>/share/hydrosteer/python/  (copied there)
//   build tree: <build>/bin/hydrosteer   ->  <build>/share/hydrosteer/python/   (a symlink to
//               the source tree's python/, made at configure time, so edits need no rebuild)
// The executable is found through /proc/self/exe, not argv[0] or the working directory, and no
// source-tree path is compiled in: an installed CLI can never pick up a checkout's scripts.
#include <filesystem>
#include <string>

namespace hydrosteer::cli {

/// The directory holding the scripts: <dir of /proc/self/exe>/HYDROSTEER_SCRIPT_DIR_FROM_BIN,
/// normalised. Not checked for existence (script_path does that).
std::filesystem::path script_dir();

/// The path of script `name` (e.g. "make_report.py") in `dir`, or in script_dir() when `dir`
/// is empty. Throws std::runtime_error naming the path looked at when the file does not exist.
std::filesystem::path script_path(const std::string& name, const std::filesystem::path& dir = {});

}  // namespace hydrosteer::cli
