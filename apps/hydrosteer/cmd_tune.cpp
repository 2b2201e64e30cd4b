// `hydrosteer tune`: the fair-comparison tuning on its own. Every paper controller (PID, ABC,
// ABSMC-DO) gets the same budget of cost evaluations on the nominal scenario (4.2.1) with the
// same seeded optimiser (analysis/tuning.hpp); the tuned gains go to a JSON file that
// `hydrosteer reproduce --gains FILE` reads.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "hydrosteer/analysis/batch.hpp"
#include "hydrosteer/analysis/cutting_load.hpp"
#include "hydrosteer/analysis/reproduction.hpp"
#include "hydrosteer/io/atomic_file.hpp"
#include "hydrosteer/campaign/config.hpp"
#include "hydrosteer/campaign/runner.hpp"
#include "hydrosteer/io/error.hpp"
#include "progress_bar.hpp"

namespace hydrosteer::cli {

namespace {
struct TuneOptions {
  std::string out = "out/tune/gains.json";
  int evaluations = 300;
  std::uint64_t seed = 1;
  int threads = 0;
  double duration_s = analysis::kPaperDuration_s;
  bool quiet = false;
  std::string campaign;          ///< robust tuning over this campaign's samples
  std::string statistic = "mean";
};

/// The fair comparison's tuning: PID, ABC and ABSMC-DO on the nominal scenario, in parallel.
std::vector<analysis::TunedController> tune_nominal(const TuneOptions& o) {
  sim::Scenario s = analysis::paper_scenario(analysis::PaperExperiment::kNoDisturbance);
  s.simulation.duration_s = o.duration_s;
  const analysis::Experiment e = analysis::make_experiment(s);
  analysis::TuningSettings settings;
  settings.evaluations = o.evaluations;
  settings.seed = o.seed;
  const auto starts = analysis::tuning_starts();
  ProgressBar bar(!o.quiet);
  return analysis::run_batch(
      starts.size(), o.seed, [](std::size_t i, analysis::SplitMix64&) { return i; },
      [&](std::size_t i) {
        const std::string stage = "tuning " + starts[i].label;
        return analysis::tune(e, starts[i].config, settings, {},
                              [&](int done, int total, double) { bar.update(stage, done, total); });
      },
      analysis::BatchOptions{o.threads});
}

/// `tune --campaign`: each controller of the campaign tuned on the campaign's samples (all of
/// them, fixed: common random numbers) for the chosen statistic of the cost.
std::vector<analysis::TunedController> tune_over_campaign(const TuneOptions& o,
                                                          std::vector<std::string>& labels) {
  const campaign::Campaign campaign = campaign::load_campaign(o.campaign);
  const campaign::CampaignRunner runner(campaign);
  std::vector<analysis::Experiment> samples;
  samples.reserve(campaign.plan.sample_count());
  for (std::size_t s = 0; s < campaign.plan.sample_count(); ++s) {
    samples.push_back(runner.sample_experiment(s));
  }
  const std::map<std::string, analysis::RobustStatistic> statistics{
      {"mean", analysis::RobustStatistic::kMean},
      {"p95", analysis::RobustStatistic::kP95},
      {"max", analysis::RobustStatistic::kMax}};
  analysis::RobustTuningSettings settings;
  settings.search.evaluations = o.evaluations;
  settings.search.seed = o.seed;
  settings.statistic = statistics.at(o.statistic);
  settings.threads = o.threads;
  analysis::RunOptions options;
  options.transient_s = campaign.transient_s;
  ProgressBar bar(!o.quiet);
  std::vector<analysis::TunedController> tuned;
  for (const auto& controller : campaign.controllers) {
    const std::string stage = fmt::format("tuning {} ({} samples)", controller.label,
                                          samples.size());
    tuned.push_back(analysis::tune_robust(samples, controller.config, settings, options,
                                          [&](int done, int total, double) {
                                            bar.update(stage, done, total);
                                          }));
    labels.push_back(controller.label);
  }
  return tuned;
}
}  // namespace

void register_tune(CLI::App& app) {
  auto o = std::make_shared<TuneOptions>();
  CLI::App* cmd = app.add_subcommand(
      "tune",
      "Tune PID, ABC and ABSMC-DO with the same budget of cost evaluations on the nominal "
      "scenario (paper 4.2.1): Latin hypercube + NLopt Subplex over log-scaled gain bounds, "
      "cost = RMSE after 0.5 s with small chattering/saturation penalties "
      "(docs/experiments.md). Writes the gains as JSON for `reproduce --gains`.");
  cmd->add_option("--out", o->out, "Gains file to write (JSON)")->capture_default_str();
  cmd->add_option("--evaluations", o->evaluations, "Cost evaluations per controller (budget)")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the optimiser's exploration")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_option("--duration", o->duration_s, "Length of each tuning run, s")
      ->check(CLI::Range(0.5, 60.0))
      ->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "No progress bar");
  cmd->add_option("--campaign", o->campaign,
                  "Robust tuning: tune each controller of this campaign file on all its samples "
                  "(fixed: common random numbers) for --statistic of the cost "
                  "(docs/campaigns.md)");
  cmd->add_option("--statistic", o->statistic,
                  "With --campaign: the statistic of the per-run cost to minimise")
      ->check(CLI::IsMember({"mean", "p95", "max"}))
      ->capture_default_str();
  cmd->footer(kExitCodeHelp);
  cmd->callback([o] {
    std::vector<analysis::TunedController> tuned;
    std::vector<std::string> labels;
    try {
      tuned = o->campaign.empty() ? tune_nominal(*o) : tune_over_campaign(*o, labels);
    } catch (const io::InputError& error) {
      std::cerr << "error: " << error.what() << "\n";
      finish(kExitInvalidInput);
    } catch (const std::invalid_argument& error) {
      std::cerr << "hydrosteer tune: " << error.what() << "\n";
      finish(kExitInvalidInput);
    }
    std::vector<control::ControllerConfig> gains;
    for (const auto& t : tuned) gains.push_back(t.gains);
    const std::filesystem::path out(o->out);
    try {
      if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
      io::AtomicFileSet files;
      {
        std::ofstream file(files.add(out));
        file << analysis::gains_json(gains);
        if (!file) throw io::OutputError("cannot write " + out.string());
      }
      files.commit();
    } catch (const std::exception& error) {
      std::cerr << "hydrosteer tune: " << error.what() << "\n";
      finish(kExitInvalidInput);
    }
    for (std::size_t i = 0; i < tuned.size(); ++i) {
      std::cout << fmt::format("{:<9} start {}{:.4e} m -> tuned {:.4e} m ({} evaluations)\n",
                               labels.empty() ? analysis::controller_label(tuned[i].gains)
                                              : labels[i],
                               o->campaign.empty() ? "cost " : o->statistic + " cost ",
                               tuned[i].start_cost,
                               tuned[i].search.best_cost, tuned[i].search.evaluations);
    }
    std::cout << out.string() << "\n";
  });
}

}  // namespace hydrosteer::cli
