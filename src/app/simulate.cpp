#include "hydrosteer/app/simulate.hpp"

#include <optional>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/gains_file.hpp"
#include "hydrosteer/app/preflight.hpp"
#include "hydrosteer/app/preflight.hpp"
#include "hydrosteer/io/run_outputs.hpp"
#include "hydrosteer/app/scenario_runner.hpp"
#include "hydrosteer/io/summary.hpp"

namespace hydrosteer::app {


SimulateReport simulate(const SimulateRequest& request) {
  sim::Scenario scenario;
  std::optional<analysis::RunOutcome> maybe_outcome;
  analysis::Preflight checks;
  std::string warnings;
  try {
    io::check_output_directory(request.out_dir, io::run_output_names(request.traces));  // before work
    sim::LoadedInputs inputs;
    io::KeyPositions where;
    scenario = io::resolve_scenario(
        request.config.empty() ? std::string(kDefaultSimulateScenario) : request.config,
        request.overrides, &inputs, &where);
    if (!request.controller.empty()) io::override_controller(scenario, request.controller);
    if (!request.gains_file.empty()) io::apply_gains_file(scenario, request.gains_file);
    checks = preflight(scenario, inputs);
    require_budget(checks.budget, where);
    warnings = feasibility_warning(checks);
    if (!warnings.empty() && request.warn) request.warn(warnings);
    maybe_outcome.emplace(run_scenario(scenario, inputs));
  } catch (const io::InputError& e) {
    return {2, fmt::format("error: {}\n", e.what()), warnings};
  } catch (const io::OutputError& e) {
    return {2, fmt::format("error: {}\n", e.what()), warnings};
  } catch (const std::exception& e) {  // not the input's fault: nothing was written either
    return {3, fmt::format("internal error: {}\n", e.what()), warnings};
  }
  const analysis::RunOutcome& outcome = *maybe_outcome;
  std::vector<std::filesystem::path> files;
  try {
    files = io::write_run_outputs(request.out_dir, scenario, outcome, request.mat_version, {}, &checks,
                              request.traces);
  } catch (const io::OutputError& e) {
    return {2, fmt::format("error: {}\n", e.what()), warnings};
  } catch (const std::exception& e) {
    return {3, fmt::format("internal error: {}\n", e.what()), warnings};
  }
  const analysis::TrackingMetrics& m = outcome.metrics.whole_run;
  std::string text = fmt::format(
      "scenario   {} ({})\n"
      "run        {}: {}\n"
      "samples    {} control instants, T_c = {:g} s\n"
      "tracking   peak |e| = {:.4g} mm, RMS e = {:.4g} mm\n"
      "command    peak |u| = {:.4g} V, RMS u = {:.4g} V\n",
      scenario.name, scenario.open_loop ? "open loop" : "controller " + outcome.controller_name,
      sim::to_string(outcome.result.status), io::describe_end(outcome.result), outcome.trace->rows(),
      scenario.simulation.control_period_s, 1e3 * m.peak_abs_error_m, 1e3 * m.rmse_m,
      m.peak_abs_command_V, m.rms_command_V);
  for (const auto& file : files) text += fmt::format("wrote      {}\n", file.string());
  // The feasibility warning was handed over before the run; the others are known now.
  std::string after;
  for (const auto& w : io::run_warnings(outcome, &checks, false)) after += "warning: " + w + "\n";
  if (!after.empty() && request.warn) request.warn(after);
  return {outcome.result.ok() ? 0 : 1, text, warnings + after};
}

}  // namespace hydrosteer::app
