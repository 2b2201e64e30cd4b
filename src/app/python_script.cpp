#include "hydrosteer/app/python_script.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <iostream>

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"

#ifndef HYDROSTEER_SCRIPT_DIR_FROM_BIN
#error "HYDROSTEER_SCRIPT_DIR_FROM_BIN: set by src/app/CMakeLists.txt"
#endif

namespace hydrosteer::app {

namespace {
/// One argument for /bin/sh, verbatim: single quotes, each ' written as '\''.
std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  q += '\'';
  return q;
}
}  // namespace

std::filesystem::path script_dir() {
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) {
    throw io::InputError({}, "",
                         fmt::format("cannot locate the hydrosteer executable (/proc/self/exe: "
                                     "{}); give the script directory explicitly",
                                     error.message()));
  }
  return (exe.parent_path() / HYDROSTEER_SCRIPT_DIR_FROM_BIN).lexically_normal();
}

std::filesystem::path script_path(const std::string& name, const std::filesystem::path& dir) {
  const std::filesystem::path path = (dir.empty() ? script_dir() : dir) / name;
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw io::InputError({}, "",
                         fmt::format("script {} not found: looked at {} (installed: "
                                     "<prefix>/share/hydrosteer/python/; build tree: "
                                     "<build>/share/hydrosteer/python/, made by cmake's "
                                     "configure step)",
                                     name, path.string()));
  }
  return path;
}

int run_python_script(const std::string& python, const std::filesystem::path& script,
                      const std::vector<std::string>& args) {
  std::string command = fmt::format("{} {}", shell_quote(python), shell_quote(script.string()));
  for (const auto& a : args) command += fmt::format(" {}", shell_quote(a));
  std::cout << std::flush;  // the caller's output before the script's
  const int status = std::system(command.c_str());  // NOLINT: the figures are drawn by Python
  if (status == -1 || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

ExitCode script_exit_code(int status) noexcept {
  if (status == exit_status(ExitCode::kOk)) return ExitCode::kOk;
  if (status == exit_status(ExitCode::kInvalidInput)) return ExitCode::kInvalidInput;
  return ExitCode::kInternalError;
}

}  // namespace hydrosteer::app
