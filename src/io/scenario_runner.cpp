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
  // A loaded scenario was validated with file:line; one changed since (a controller override,
  // a built-in) is checked here against the same rules the constructors apply.
  if (const auto errors = sim::validate(scenario); !errors.empty()) {
    std::string message = errors.front().message;
    if (errors.size() > 1) message += fmt::format(" (and {} more)", errors.size() - 1);
    throw InputError({}, errors.front().key, message);
  }
  const analysis::Experiment experiment = analysis::make_experiment(scenario, inputs);
  return analysis::run(experiment, options);
}

}  // namespace hydrosteer::io
