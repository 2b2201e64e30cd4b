#include "script_options.hpp"

#include <iostream>

#include <fmt/format.h>

#include "commands.hpp"

namespace hydrosteer::cli {

void add_python_options(CLI::App* cmd, app::PythonScripts& scripts) {
  cmd->add_option("--python", scripts.python, "Python interpreter with numpy, scipy, matplotlib")
      ->capture_default_str();
  cmd->add_option("--python-dir", scripts.dir,
                  "Directory holding hydrosteer's python scripts (default: the one installed "
                  "with the CLI, <prefix>/share/hydrosteer/python; in a build tree "
                  "<build>/share/...)");
}

std::string script_failure_text(const std::string& command, const app::PythonScripts& scripts,
                                const std::string& script, int status) {
  return fmt::format("hydrosteer {}: {} {} failed (exit status {}); does the interpreter "
                     "have numpy, scipy and matplotlib?\n",
                     command, scripts.python, script, status);
}

void run_script_or_finish(const std::string& command, const std::string& script_name,
                          const app::PythonScripts& scripts, const std::vector<std::string>& args) {
  const std::filesystem::path script = call_pipeline(
      [&] { return app::script_path(script_name, scripts.dir); }, "hydrosteer " + command + ": ");
  const int status = app::run_python_script(scripts.python, script, args);
  const ExitCode code = app::script_exit_code(status);
  if (code == ExitCode::kInternalError) {
    std::cerr << script_failure_text(command, scripts, script.string(), status);
  }
  finish(code);
}

}  // namespace hydrosteer::cli
