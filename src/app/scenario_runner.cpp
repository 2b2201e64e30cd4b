#include "hydrosteer/app/scenario_runner.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "hydrosteer/app/preflight.hpp"
#include "hydrosteer/io/error.hpp"

namespace hydrosteer::app {

namespace {

/// A loaded scenario was validated with file:line; one changed since (a controller override,
/// a built-in) is checked here against the same rules the constructors apply.
void require_valid(const sim::Scenario& scenario) {
  if (const auto errors = sim::validate(scenario); !errors.empty()) {
    std::string message = errors.front().message;
    if (errors.size() > 1) message += fmt::format(" (and {} more)", errors.size() - 1);
    throw io::InputError({}, errors.front().key, message);
  }
}

analysis::RunOptions options_for(bool record_trace) {
  analysis::RunOptions options;
  options.record_trace = record_trace;
  options.compound_disturbance = false;
  return options;
}

}  // namespace

analysis::Experiment experiment(const sim::Scenario& scenario, const sim::LoadedInputs& inputs,
                                const io::KeyPositions* where) {
  try {
    return analysis::make_experiment(scenario, inputs);
  } catch (const std::invalid_argument& e) {  // settings the assembly rejects
    throw assembly_refusal(scenario, where != nullptr ? *where : io::KeyPositions(scenario.name),
                           e.what());
  }
}

analysis::RunOutcome run_scenario(const analysis::Experiment& experiment, bool record_trace) {
  require_valid(experiment.scenario());
  return analysis::run(experiment, options_for(record_trace));
}

analysis::RunOutcome run_scenario(const sim::Scenario& scenario, const sim::LoadedInputs& inputs,
                                  bool record_trace) {
  require_valid(scenario);
  const analysis::Experiment experiment = analysis::make_experiment(scenario, inputs);
  return analysis::run(experiment, options_for(record_trace));
}

}  // namespace hydrosteer::app
