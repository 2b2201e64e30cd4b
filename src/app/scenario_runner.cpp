#include "hydrosteer/app/scenario_runner.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"

namespace hydrosteer::app {

analysis::RunOutcome run_scenario(const sim::Scenario& scenario, const sim::LoadedInputs& inputs) {
  analysis::RunOptions options;
  options.record_trace = true;
  options.compound_disturbance = false;
  // A loaded scenario was validated with file:line; one changed since (a controller override,
  // a built-in) is checked here against the same rules the constructors apply.
  if (const auto errors = sim::validate(scenario); !errors.empty()) {
    std::string message = errors.front().message;
    if (errors.size() > 1) message += fmt::format(" (and {} more)", errors.size() - 1);
    throw io::InputError({}, errors.front().key, message);
  }
  const analysis::Experiment experiment = analysis::make_experiment(scenario, inputs);
  return analysis::run(experiment, options);
}

}  // namespace hydrosteer::app
