// `hydrosteer simulate`: run one scenario and write its trace and summary.
#include <iostream>
#include <map>
#include <memory>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "commands.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/app/simulate.hpp"

namespace hydrosteer::cli {

namespace {
struct SimulateOptions {
  std::string config;
  std::string out = "out/simulate";
  std::string controller;
  std::string gains;
  std::vector<std::string> sets;
  std::string trace = "mat";
  bool mat73 = false;
};
}  // namespace

void register_simulate(CLI::App& app) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      fmt::format("Run one scenario (closed loop, or open loop if the scenario has [open_loop]) "
                  "and write DIR/summary.json and the trace (--trace). Without --config: {}, "
                  "the paper's main result (ABSMC-DO, no disturbance, the reproduction's "
                  "feasible reference).",
                  app::kDefaultSimulateScenario));
  add_scenario_options(*cmd, options->config, options->sets);
  cmd->add_option("--out", options->out, "Output directory (created if missing)")
      ->capture_default_str();
  cmd->add_option("--controller", options->controller,
                  fmt::format("Replace the scenario's controller by this type with the paper's "
                              "published gains (Section 4.1; proportional: its defaults): {}",
                              fmt::join(io::controller_type_names(), ", ")));
  cmd->add_option("--gains", options->gains,
                  "Gains JSON as `tune` and `reproduce` write it: the controller of the run's "
                  "type from it (a file with one controller: that one)");
  cmd->add_option("--trace", options->trace,
                  "Trace files: none (summary.json only), csv (trace.csv), mat (trace.mat, "
                  "with the settings struct), all")
      ->check(CLI::IsMember({"none", "csv", "mat", "all"}))
      ->capture_default_str();
  cmd->add_flag("--mat73", options->mat73, "Write trace.mat as MATLAB 7.3 (HDF5) instead of v5");
  cmd->footer(kExitCodeHelp);
  cmd->callback([options] {
    app::SimulateRequest request{options->config, options->out, options->controller,
                                options->mat73 ? io::MatVersion::kV73 : io::MatVersion::kV5,
                                [](const std::string& warning) { std::cerr << warning << std::flush; }};
    const std::map<std::string, io::TraceFormat> traces{{"none", io::TraceFormat::kNone},
                                                        {"csv", io::TraceFormat::kCsv},
                                                        {"mat", io::TraceFormat::kMat},
                                                        {"all", io::TraceFormat::kAll}};
    request.traces = traces.at(options->trace);
    request.gains_file = options->gains;
    try {
      request.overrides = parse_overrides(options->sets);
    } catch (const io::InputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      finish(kExitInvalidInput);
    }
    const app::SimulateReport report = app::simulate(request);
    (report.exit_code >= kExitInvalidInput ? std::cerr : std::cout) << report.text;
    finish(report.exit_code);
  });
}

}  // namespace hydrosteer::cli
