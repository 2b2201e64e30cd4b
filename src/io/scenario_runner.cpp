#include "hydrosteer/io/scenario_runner.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"

namespace hydrosteer::io {

std::string describe_end(const sim::RunResult& r) {
  if (r.ok()) return fmt::format("completed at t = {:g} s", r.stop_time_s);
  const auto& x = r.final_state;
  return fmt::format(
      "run stopped at t = {:g} s: {}; state: position {:g} m, velocity {:g} m/s, p1 {:g} Pa, "
      "p2 {:g} Pa, spool {:g} m, spool velocity {:g} m/s (the trace up to then is kept)",
      r.stop_time_s, sim::to_string(r.status), x.position(), x.velocity(), x.pressure1(),
      x.pressure2(), x.spool_position(), x.spool_velocity());
}

RunOutcome run_scenario(const sim::Scenario& scenario, const sim::LoadedInputs& inputs) {
  analysis::RunOptions options;
  options.record_trace = true;
  options.compound_disturbance = false;
  try {
    const analysis::Experiment experiment = analysis::make_experiment(scenario, inputs);
    return analysis::run(experiment, options);
  } catch (const std::invalid_argument& e) {
    // A constructor rejected the configuration (gains, settings): invalid input.
    throw InputError({scenario.name}, "", e.what());
  }
}

}  // namespace hydrosteer::io
