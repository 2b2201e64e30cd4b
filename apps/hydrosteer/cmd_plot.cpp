// `hydrosteer plot DIR` and `hydrosteer compare DIR...`: figures and a metrics table of
// simulate/run output directories, drawn by python/plot_run.py (docs/cli.md).
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "script_options.hpp"

namespace hydrosteer::cli {

namespace {

constexpr const char* kScript = "plot_run.py";

bool has_trace(const std::filesystem::path& dir) {
  return std::filesystem::is_regular_file(dir / "trace.mat") ||
         std::filesystem::is_regular_file(dir / "trace.csv");
}

/// Runs plot_run.py with `args`, ending the subcommand with its status (python_script.hpp).
void run_plot_script(const char* name, const app::PythonScripts& scripts,
                     const std::vector<std::string>& args) {
  run_script_or_finish(name, kScript, scripts, args);
}

struct PlotOptions {
  std::string dir;
  app::PythonScripts scripts;
};

struct CompareOptions {
  std::vector<std::string> dirs;
  std::string out = "compare.png";
  app::PythonScripts scripts;
};

}  // namespace

void register_plot(CLI::App& app) {
  auto o = std::make_shared<PlotOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plot",
      "Draw DIR/plot.png and DIR/plot.svg from a simulate or run output directory: position "
      "and reference, tracking error, command voltage and the two chamber pressures over time "
      "(from trace.mat, else trace.csv; title from summary.json).");
  cmd->add_option("DIR", o->dir, "Output directory of simulate or run")->required();
  add_python_options(cmd, o->scripts);
  cmd->footer(app::exit_code_help());
  cmd->callback([o] {
    if (!std::filesystem::is_directory(o->dir)) {
      std::cerr << "hydrosteer plot: " << o->dir << " is not a directory\n";
      finish(ExitCode::kInvalidInput);
    }
    if (!has_trace(o->dir)) {
      std::cerr << "hydrosteer plot: " << o->dir
                << " has no trace.mat or trace.csv (was it run with --trace none?)\n";
      finish(ExitCode::kInvalidInput);
    }
    run_plot_script("plot", o->scripts, {"plot", o->dir});
  });
}

void register_compare(CLI::App& app) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "Print a table of the runs' summary.json metrics (one row per directory) and draw their "
      "tracking errors over time into one figure (--out).");
  cmd->add_option("DIR", o->dirs, "Output directories of simulate or run")->required();
  cmd->add_option("--out", o->out,
                  "Overlay figure; the format follows the extension (.png, .svg, .pdf)")
      ->capture_default_str();
  add_python_options(cmd, o->scripts);
  cmd->footer(app::exit_code_help());
  cmd->callback([o] {
    for (const auto& dir : o->dirs) {
      if (!std::filesystem::is_regular_file(std::filesystem::path(dir) / "summary.json")) {
        std::cerr << "hydrosteer compare: " << dir
                  << " has no summary.json (not a simulate or run output directory)\n";
        finish(ExitCode::kInvalidInput);
      }
    }
    std::vector<std::string> args{"compare", "--out", o->out};
    args.insert(args.end(), o->dirs.begin(), o->dirs.end());
    run_plot_script("compare", o->scripts, args);
  });
}

}  // namespace hydrosteer::cli
