#include "hydrosteer/app/simulate.hpp"

#include <future>

#include <fmt/format.h>

#include "hydrosteer/app/preflight.hpp"
#include "hydrosteer/app/scenario_runner.hpp"
#include "hydrosteer/io/run_outputs.hpp"
#include "hydrosteer/io/summary.hpp"

namespace hydrosteer::app {

SimulatedRun simulate_run(const ResolvedScenario& resolved, const WarningCallback& warn,
                          const SimulateRunOptions& options) {
  SimulatedRun run;
  run.scenario = resolved.scenario;
  // One assembly (reference tabulated, plants built) for the preflight and the run.
  const analysis::Experiment experiment = app::experiment(run.scenario, resolved.inputs, &resolved.positions);
  std::future<analysis::RunOutcome> concurrent;  // joined (its destructor) before `experiment` goes
  run.preflight = preflight(experiment, [&](const analysis::ScenarioBudget& budget) {
    require_budget(budget, resolved.positions);  // refused: nothing has started
    if (options.concurrent_feasibility) {
      concurrent = std::async(std::launch::async, [&experiment, &options] {
        return run_scenario(experiment, options.record_trace);
      });
    }
  });
  run.warnings = feasibility_warning(run.preflight);
  if (!run.warnings.empty() && warn) warn(run.warnings);
  // A scenario the run refuses (sim::validate) throws here, after the warning, as before.
  run.outcome = concurrent.valid() ? concurrent.get()
                                   : run_scenario(experiment, options.record_trace);
  return run;
}

SimulateResult simulate(const SimulateRequest& request) {
  io::check_output_directory(request.out_dir, io::run_output_names(request.traces));  // first
  SimulateResult result;
  SimulateRunOptions options;
  options.record_trace = request.traces != io::TraceFormat::kNone;
  options.concurrent_feasibility = true;
  result.run = simulate_run(resolve(request.scenario, kDefaultSimulateScenario), request.warn,
                            options);
  const SimulatedRun& run = result.run;
  result.files = io::write_run_outputs(request.out_dir, run.scenario, run.outcome,
                                       request.mat_version, {}, &run.preflight, request.traces);
  // The feasibility warning was handed over before the run; the others are known now.
  std::string after;
  for (const auto& w : io::run_warnings(run.outcome, &run.preflight, false)) {
    after += "warning: " + w + "\n";
  }
  if (!after.empty() && request.warn) request.warn(after);
  result.warnings = run.warnings + after;
  result.code = run.outcome.result.ok() ? ExitCode::kOk : ExitCode::kRunFailed;
  return result;
}

std::string simulate_text(const SimulateResult& result) {
  const SimulatedRun& run = result.run;
  const analysis::TrackingMetrics& m = run.outcome.metrics.whole_run;
  std::string text = fmt::format(
      "scenario   {} ({})\n"
      "run        {}: {}\n"
      "samples    {} control instants, T_c = {:g} s\n"
      "tracking   peak |e| = {:.4g} mm, RMS e = {:.4g} mm\n"
      "command    peak |u| = {:.4g} V, RMS u = {:.4g} V\n",
      run.scenario.name,
      run.scenario.open_loop ? "open loop" : "controller " + run.outcome.controller_name,
      sim::to_string(run.outcome.result.status), io::describe_end(run.outcome.result),
      io::run_rows(run.outcome), run.scenario.simulation.control_period_s,
      1e3 * m.peak_abs_error_m, 1e3 * m.rmse_m, m.peak_abs_command_V, m.rms_command_V);
  for (const auto& file : result.files) text += fmt::format("wrote      {}\n", file.string());
  return text;
}

}  // namespace hydrosteer::app
