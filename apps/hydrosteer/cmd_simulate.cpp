// `hydrosteer simulate`: run one scenario and write its trace and summary.
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/simulate.hpp"

namespace hydrosteer::cli {

namespace {
struct SimulateOptions {
  std::string config;
  std::string out = "out/simulate";
  std::string controller;
  bool mat73 = false;
};
}  // namespace

void register_simulate(CLI::App& app) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Run one scenario (closed loop, or open loop if the scenario has [open_loop]) and write "
      "DIR/trace.csv, DIR/trace.mat and DIR/summary.json. Without --config: the built-in "
      "paper rig (every default).");
  cmd->add_option("--config", options->config,
                  fmt::format("Scenario TOML file (docs/configuration.md) or built-in name ({})",
                              fmt::join(io::builtin_scenario_names(), ", ")));
  cmd->add_option("--out", options->out, "Output directory (created if missing)")
      ->capture_default_str();
  cmd->add_option("--controller", options->controller,
                  fmt::format("Replace the scenario's controller by this type with its default "
                              "gains: {}",
                              fmt::join(io::controller_type_names(), ", ")));
  cmd->add_flag("--mat73", options->mat73, "Write trace.mat as MATLAB 7.3 (HDF5) instead of v5");
  cmd->footer(kExitCodeHelp);
  cmd->callback([options] {
    const io::SimulateReport report = io::simulate(
        {options->config, options->out, options->controller,
         options->mat73 ? io::MatVersion::kV73 : io::MatVersion::kV5,
         [](const std::string& warning) { std::cerr << warning << std::flush; }});
    (report.exit_code >= kExitInvalidInput ? std::cerr : std::cout) << report.text;
    finish(report.exit_code);
  });
}

}  // namespace hydrosteer::cli
