#include "hydrosteer/analysis/interleaved.hpp"

#include <stdexcept>
#include <string>

namespace hydrosteer::analysis {

namespace detail {
void require_same_sizes(std::size_t simulators, std::size_t controllers, std::size_t observers,
                        std::size_t results) {
  if (controllers != simulators || observers != simulators || results != simulators) {
    throw std::invalid_argument(
        "run_lockstep: one controller, one observer and one result per simulator (got " +
        std::to_string(simulators) + " simulators, " + std::to_string(controllers) +
        " controllers, " + std::to_string(observers) + " observers, " + std::to_string(results) +
        " results)");
  }
}
}  // namespace detail

std::vector<RunOutcome> run_interleaved(std::span<const Experiment> experiments,
                                        const RunOptions& options, std::size_t interleave) {
  if (interleave == 0) {
    throw std::invalid_argument("run_interleaved: interleave must be >= 1 (1 = one run at a time)");
  }
  std::vector<RunOutcome> outcomes(experiments.size());
  // What run(experiment, options) does for a closed loop without a trace, for a group at once.
  std::vector<std::size_t> group;
  std::vector<sim::Simulator> simulators;
  std::vector<control::AnyController> controllers;
  std::vector<MetricsObserver> observers;
  std::vector<sim::RunResult> results;
  group.reserve(interleave);
  simulators.reserve(interleave);
  controllers.reserve(interleave);
  observers.reserve(interleave);
  const auto run_group = [&] {
    results.assign(group.size(), sim::RunResult{});
    run_lockstep(std::span(simulators), std::span(controllers), std::span(observers),
                 std::span(results));
    for (std::size_t j = 0; j < group.size(); ++j) {
      RunOutcome& outcome = outcomes[group[j]];
      outcome.result = results[j];
      outcome.metrics = observers[j].result();
      outcome.controller_name = std::string(control::type_name(controllers[j]));
    }
    group.clear();
    simulators.clear();
    controllers.clear();
    observers.clear();
  };
  for (std::size_t i = 0; i < experiments.size(); ++i) {
    const Experiment& experiment = experiments[i];
    if (options.record_trace || experiment.scenario().open_loop) {
      outcomes[i] = run(experiment, options);
      continue;
    }
    group.push_back(i);
    simulators.push_back(experiment.simulator());
    controllers.push_back(experiment.controller());
    observers.emplace_back(options.transient_s);
    if (group.size() == interleave) run_group();
  }
  if (!group.empty()) run_group();
  return outcomes;
}

}  // namespace hydrosteer::analysis
