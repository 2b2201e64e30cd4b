#include "hydrosteer/app/uncertainty.hpp"

#include <algorithm>

#include <fmt/format.h>
#include <utility>

#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/analysis/reproduction.hpp"
#include "hydrosteer/campaign/config.hpp"
#include "hydrosteer/campaign/runner.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/scenario_toml.hpp"

#include <cctype>
#include <fstream>

namespace hydrosteer::app {

namespace {

/// Quick mode: the protocol end to end at its smallest.
constexpr int kQuickEvaluationsPerGain = 2;
constexpr std::size_t kQuickDraws = 2;
constexpr double kQuickDuration_s = 2.0;

/// `scenario` shortened for a smoke test, resting on the reference's start.
sim::Scenario shortened(sim::Scenario s, double duration_s) {
  s.simulation.duration_s = duration_s;
  s.simulation.initial_position_m =
      sim::evaluate(sim::build_reference(s.reference, duration_s, {}), 0.0).position_m;
  if (s.disturbance.off_s > duration_s && s.disturbance.on_s >= duration_s) {
    s.disturbance.on_s = 0.5 * duration_s;  // keep the force inside the run
  }
  return s;
}

}  // namespace

UncertaintyResult compare_over_uncertainty(const UncertaintyRequest& request,
                                           const analysis::UncertaintyProgress& progress) {
  campaign::CampaignLoadOptions tuning_options;
  if (request.quick) tuning_options.draws = kQuickDraws;
  const campaign::Campaign tuning = campaign::load_campaign(request.campaign, tuning_options);
  campaign::CampaignLoadOptions heldout_options;
  heldout_options.draws = request.quick ? kQuickDraws : request.heldout_draws;
  heldout_options.seed = request.heldout_campaign_seed;
  const campaign::Campaign heldout = campaign::load_campaign(request.campaign, heldout_options);

  analysis::UncertaintySettings settings = request.settings;
  settings.transient_s = tuning.transient_s;
  if (request.quick) settings.evaluations_per_gain = kQuickEvaluationsPerGain;
  const auto prepared = [&](sim::Scenario s) {
    return request.quick ? shortened(std::move(s), kQuickDuration_s) : s;
  };

  // The tuning sample: every draw of the file as the campaign runner builds it (its plant,
  // noise and force), fixed for the whole search.
  std::vector<analysis::Experiment> sample;
  for (std::size_t i = 0; i < tuning.plan.sample_count(); ++i) {
    sample.push_back(analysis::make_experiment(prepared(campaign::sample_scenario(tuning, i))));
  }
  // The held-out rigs: other draws; their noise seeds are set per run.
  UncertaintyResult out;
  out.campaign_name = tuning.name;
  out.parameter_keys = heldout.plan.parameter_keys();
  std::vector<analysis::UncertainRig> rigs;
  std::vector<double> values(heldout.fields.size());
  for (std::size_t i = 0; i < heldout.plan.sample_count(); ++i) {
    analysis::UncertainRig rig;
    rig.sample = i;
    rig.scenario = prepared(campaign::sample_scenario(heldout, i));
    heldout.plan.sample(i, values);
    for (std::size_t k = 0; k < values.size(); ++k) {
      rig.parameters.emplace_back(out.parameter_keys[k], values[k]);
    }
    rigs.push_back(std::move(rig));
  }
  std::vector<analysis::UncertainController> controllers;
  for (const auto& c : tuning.controllers) {
    const bool ours = std::holds_alternative<control::ArcLesoGains>(c.config);
    controllers.push_back({c.label, c.config, {}, analysis::model_parameters_used(c.config), ours});
  }
  std::vector<std::uint64_t> seeds = request.heldout_seeds;
  std::vector<std::uint64_t> change_seeds = request.change_seeds;
  if (request.quick) {
    seeds.resize(std::min<std::size_t>(1, seeds.size()));
    change_seeds.resize(std::min<std::size_t>(1, change_seeds.size()));
  }
  out.comparison = analysis::compare_uncertain(settings, std::move(controllers), sample,
                                               std::move(rigs), std::move(seeds), progress);
  std::vector<control::ControllerConfig> gains;
  for (const auto& t : out.comparison.tuned) gains.push_back(t.tuned.gains);
  const auto changes = analysis::one_at_a_time_changes();
  out.changes = analysis::one_at_a_time(prepared(tuning.base), gains, changes, change_seeds,
                                        settings.transient_s, settings.threads);
  return out;
}

std::vector<std::string> write_uncertainty_replays(const analysis::UncertaintyComparison& c,
                                                   const std::filesystem::path& dir,
                                                   io::AtomicFileSet& files) {
  std::vector<std::string> commands;
  std::vector<control::ControllerConfig> gains;
  for (std::size_t i = 0; i < c.controllers.size(); ++i) {
    const analysis::UncertainRun& worst = c.runs[i][c.summaries[i].worst_run];
    sim::Scenario s = analysis::with_seed(c.rigs[worst.rig].scenario, worst.seed);
    s.controller = c.tuned[i].tuned.gains;
    s.open_loop = false;
    std::string label = c.controllers[i].label;
    for (char& ch : label) {
      ch = std::isalnum(static_cast<unsigned char>(ch)) ? static_cast<char>(std::tolower(ch)) : '_';
    }
    s.name = "uncertainty_worst_" + label;
    s.description = fmt::format(
        "The worst held-out run of {} over U: rig {} (draw {} of the "
        "held-out sample), noise seed {}, the gains tuned over U.",
        c.controllers[i].label, worst.rig, c.rigs[worst.rig].sample, worst.seed);
    const std::filesystem::path file = dir / "uncertainty" / ("worst_" + label + ".toml");
    std::filesystem::create_directories(file.parent_path());
    std::ofstream out(files.add(file));
    out << io::scenario_to_toml(s);
    if (!out) throw io::OutputError("cannot write " + file.string());
    commands.push_back("hydrosteer simulate --config " + file.string() + " --out " +
                       (dir / "uncertainty" / ("replay_" + label)).string());
    gains.push_back(c.tuned[i].tuned.gains);
  }
  std::ofstream g(files.add(dir / "gains_uncertainty.json"));
  g << analysis::gains_json(gains);
  if (!g) throw io::OutputError("cannot write gains_uncertainty.json");
  return commands;
}

}  // namespace hydrosteer::app
