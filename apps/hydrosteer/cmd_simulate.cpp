// `hydrosteer simulate`: run one scenario and write its trace and summary (app::simulate).
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "hydrosteer/io/trace_writers.hpp"
#include "hydrosteer/app/simulate.hpp"

namespace hydrosteer::cli {

namespace {
struct SimulateOptions {
  app::SimulateRequest request;
  std::vector<std::string> sets;
  std::string gains;
  std::string trace = "mat";
  bool mat73 = false;
};
}  // namespace

void register_simulate(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  app::ScenarioSource& source = o->request.scenario;
  o->request.out_dir = "out/simulate";
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      fmt::format("Run one scenario (closed loop, or open loop if the scenario has [open_loop]) "
                  "and write DIR/summary.json and the trace (--trace). Without --config: {}, "
                  "the paper's main result (ABSMC-DO, no disturbance, the reproduction's "
                  "feasible reference).",
                  app::kDefaultSimulateScenario));
  add_scenario_options(*cmd, source.config, o->sets);
  cmd->add_option("--out", o->request.out_dir, "Output directory (created if missing)")
      ->capture_default_str();
  cmd->add_option("--controller", source.controller,
                  "Replace the scenario's controller by this type with the paper's published "
                  "gains (Section 4.1; proportional: its defaults): " + controller_option_help());
  cmd->add_option("--gains", o->gains,
                  "Gains JSON as `tune` and `reproduce` write it: the controller of the run's "
                  "type from it (a file with one controller: that one)");
  cmd->add_option("--trace", o->trace,
                  "Trace files: none (summary.json only), csv (trace.csv), mat (trace.mat, "
                  "with the settings struct), all")
      ->check(CLI::IsMember(io::trace_format_names()))
      ->capture_default_str();
  cmd->add_flag("--mat73", o->mat73, "Write trace.mat as MATLAB 7.3 (HDF5) instead of v5");
  cmd->footer(app::exit_code_help());
  cmd->callback([o] {
    app::SimulateRequest& request = o->request;
    request.traces = *io::trace_format_named(o->trace);
    request.mat_version = o->mat73 ? io::MatVersion::kV73 : io::MatVersion::kV5;
    request.scenario.gains_file = o->gains;
    request.warn = [](const std::string& warning) { std::cerr << warning << std::flush; };
    const app::SimulateResult result = call_pipeline([&] {
      request.scenario.overrides = parse_overrides(o->sets);
      return app::simulate(request);
    });
    std::cout << app::simulate_text(result);
    finish(result.code);
  });
}

}  // namespace hydrosteer::cli
