// Links hydrosteer::hydrosteer: loads the built-in nominal scenario through io and runs it
// (CVODE, TBB, NLopt, matio and toml++ all reachable).
#include <cstdio>

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/scenario_runner.hpp"

int main() {
  using namespace hydrosteer;
  sim::Scenario scenario = io::resolve_scenario("nominal");
  scenario.simulation.duration_s = 1.0;
  scenario.simulation.integrator = sim::PlantIntegrator::kCvode;
  const io::RunOutcome outcome = io::run_scenario(scenario);
  std::printf("full consumer: %s\n", sim::to_string(outcome.result.status));
  return outcome.result.ok() ? 0 : 1;
}
