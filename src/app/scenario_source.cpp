#include "hydrosteer/app/scenario_source.hpp"

#include "hydrosteer/io/gains_file.hpp"

namespace hydrosteer::app {

ResolvedScenario resolve(const ScenarioSource& source, std::string_view default_config) {
  ResolvedScenario r;
  r.scenario = io::resolve_scenario(
      source.config.empty() ? std::string(default_config) : source.config, source.overrides,
      &r.inputs, &r.positions);
  if (!source.controller.empty()) io::override_controller(r.scenario, source.controller);
  if (!source.gains_file.empty()) io::apply_gains_file(r.scenario, source.gains_file);
  return r;
}

}  // namespace hydrosteer::app
