// Links hydrosteer::hydrosteer: loads the built-in nominal scenario through io, runs it (CVODE,
// TBB, NLopt and toml++ all reachable) and writes its trace as a .mat, which loads the installed
// matio plug-in (run.sh checks which file was loaded), and stores the run in a campaign
// database beside it (SQLite, which the exported hydrosteer::io links). Usage: consumer [OUT.mat]
#include <cmath>
#include <cstdio>
#include <string>

#include "hydrosteer/campaign/store.hpp"

#include "hydrosteer/io/config.hpp"
#include "hydrosteer/app/scenario_runner.hpp"
#include "hydrosteer/io/trace_writers.hpp"

int main(int argc, char** argv) {
  using namespace hydrosteer;
  sim::Scenario scenario = io::resolve_scenario("nominal");
  scenario.simulation.duration_s = 1.0;
  scenario.simulation.integrator = sim::PlantIntegrator::kCvode;
  const analysis::RunOutcome outcome = app::run_scenario(scenario);
  std::printf("full consumer: %s\n", sim::to_string(outcome.result.status));
  if (argc > 1) {
    io::write_trace_mat(argv[1], *outcome.trace);
    campaign::CampaignLayout layout{"consumer", 1, {}, {"rms_error_m"}, {"absmc-do"}};
    campaign::CampaignStore store =
        campaign::CampaignStore::create(std::string(argv[1]) + ".sqlite", "consumer", layout);
    const campaign::CampaignRunRecord run{0, 0, 0, 1, {}, "completed", "", {std::nan("")}, 0.0};
    store.store({&run, 1});
    std::printf("full consumer: %zu run stored\n", store.stored_runs());
  }
  return outcome.result.ok() ? 0 : 1;
}
