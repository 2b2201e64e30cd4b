#include "python_script.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <exception>
#include <iostream>

#include <fmt/format.h>

#include "commands.hpp"
#include "script_path.hpp"

namespace hydrosteer::cli {

namespace {
/// One argument for /bin/sh, verbatim: single quotes, each ' written as '\''.
std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

void add_python_options(CLI::App* cmd, PythonScripts& scripts) {
  cmd->add_option("--python", scripts.python, "Python interpreter with numpy, scipy, matplotlib")
      ->capture_default_str();
  cmd->add_option("--python-dir", scripts.dir,
                  "Directory holding hydrosteer's python scripts (default: the one installed "
                  "with the CLI, <prefix>/share/hydrosteer/python; in a build tree "
                  "<build>/share/...)");
}

int run_python_script(const std::string& python, const std::filesystem::path& script,
                      const std::vector<std::string>& args) {
  std::string command = shell_quote(python) + " " + shell_quote(script.string());
  for (const auto& a : args) command += " " + shell_quote(a);
  std::cout << std::flush;  // our output before the script's
  const int status = std::system(command.c_str());  // NOLINT: the figures are drawn by Python
  if (status == -1 || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

void run_script_or_finish(const std::string& command, const std::string& script_name,
                          const PythonScripts& scripts, const std::vector<std::string>& args) {
  std::filesystem::path script;
  try {
    script = script_path(script_name, scripts.dir);
  } catch (const std::exception& error) {
    std::cerr << "hydrosteer " << command << ": " << error.what() << "\n";
    finish(kExitInvalidInput);
  }
  const int status = run_python_script(scripts.python, script, args);
  if (status == kExitOk) return;
  if (status == kExitInvalidInput) finish(status);
  std::cerr << fmt::format("hydrosteer {}: {} {} failed (exit status {}); does the interpreter "
                           "have numpy, scipy and matplotlib?\n",
                           command, scripts.python, script.string(), status);
  finish(kExitInternalError);
}

}  // namespace hydrosteer::cli
