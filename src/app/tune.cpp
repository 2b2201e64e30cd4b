#include "hydrosteer/app/tune.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "hydrosteer/analysis/batch.hpp"
#include "hydrosteer/analysis/reproduction.hpp"
#include "hydrosteer/campaign/config.hpp"
#include "hydrosteer/campaign/runner.hpp"
#include "hydrosteer/io/atomic_file.hpp"
#include "hydrosteer/io/config.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/input_file.hpp"

namespace hydrosteer::app {

namespace {

/// The fair comparison's tuning: PID, ABC and ABSMC-DO on the nominal scenario, in parallel.
void tune_nominal(const TuneRequest& request, TuneResult& result) {
  sim::Scenario s = analysis::paper_scenario(analysis::PaperExperiment::kNoDisturbance);
  s.simulation.duration_s = request.duration_s;
  const analysis::Experiment e = analysis::make_experiment(s);
  analysis::TuningSettings settings;
  settings.evaluations = request.evaluations;
  settings.seed = request.seed;
  const auto starts = analysis::tuning_starts();
  result.tuned = analysis::run_batch(
      starts.size(), request.seed, [](std::size_t i, analysis::SplitMix64&) { return i; },
      [&](std::size_t i) {
        const std::string stage = "tuning " + starts[i].label;
        return analysis::tune(e, starts[i].config, settings, {}, [&](int done, int total, double) {
          if (request.progress) request.progress(stage, done, total);
        });
      },
      analysis::BatchOptions{request.threads});
  for (const auto& t : result.tuned) result.labels.push_back(analysis::controller_label(t.gains));
}

/// One controller type on a scenario: the user's file or built-in, or the nominal scenario.
void tune_on_scenario(const TuneRequest& request, TuneResult& result) {
  sim::Scenario s;
  if (request.config.empty()) {
    s = analysis::paper_scenario(analysis::PaperExperiment::kNoDisturbance);
    s.simulation.duration_s = request.duration_s;
  } else {
    s = io::resolve_scenario(request.config, {});
  }
  // Start from the scenario's own gains when they are of the asked type.
  const sim::Scenario given = s;
  io::override_controller(s, request.controller);
  if (!given.open_loop && given.controller.index() == s.controller.index()) {
    s.controller = given.controller;
  }
  const analysis::Experiment e = analysis::make_experiment(s);
  analysis::TuningSettings settings;
  settings.evaluations = request.evaluations;
  settings.seed = request.seed;
  const std::string label = analysis::controller_label(s.controller);
  const std::string stage = "tuning " + label;
  result.tuned.push_back(
      analysis::tune(e, s.controller, settings, {}, [&](int done, int total, double) {
        if (request.progress) request.progress(stage, done, total);
      }));
  result.labels.push_back(label);
}

/// Robust tuning: each controller of the campaign tuned on the campaign's samples (all of
/// them, fixed: common random numbers) for the chosen statistic of the cost.
void tune_over_campaign(const TuneRequest& request, TuneResult& result) {
  const std::map<std::string, analysis::RobustStatistic> statistics{
      {"mean", analysis::RobustStatistic::kMean},
      {"p95", analysis::RobustStatistic::kP95},
      {"max", analysis::RobustStatistic::kMax}};
  const auto statistic = statistics.find(request.statistic.empty() ? "mean" : request.statistic);
  if (statistic == statistics.end()) {
    throw io::InputError({"--statistic"}, "",
                         fmt::format("'{}': valid: mean, p95, max", request.statistic));
  }
  const campaign::Campaign campaign = campaign::load_campaign(request.campaign);
  const campaign::CampaignRunner runner(campaign);
  std::vector<analysis::Experiment> samples;
  samples.reserve(campaign.plan.sample_count());
  for (std::size_t s = 0; s < campaign.plan.sample_count(); ++s) {
    samples.push_back(runner.sample_experiment(s));
  }
  analysis::RobustTuningSettings settings;
  settings.search.evaluations = request.evaluations;
  settings.search.seed = request.seed;
  settings.statistic = statistic->second;
  settings.threads = request.threads;
  analysis::RunOptions options;
  options.transient_s = campaign.transient_s;
  if (!request.controller.empty()) {
    const auto names = control::controller_type_names();
    if (std::find(names.begin(), names.end(), request.controller) == names.end()) {
      sim::Scenario probe;
      io::override_controller(probe, request.controller);  // throws with the valid names
    }
  }
  for (const auto& controller : campaign.controllers) {
    if (!request.controller.empty()) {
      sim::Scenario probe;
      io::override_controller(probe, request.controller);
      if (probe.controller.index() != controller.config.index()) continue;
    }
    const std::string stage =
        fmt::format("tuning {} ({} samples)", controller.label, samples.size());
    result.tuned.push_back(analysis::tune_robust(
        samples, controller.config, settings, options, [&](int done, int total, double) {
          if (request.progress) request.progress(stage, done, total);
        }));
    result.labels.push_back(controller.label);
  }
}

}  // namespace

TuneResult tune(const TuneRequest& request) {
  if (request.campaign.empty() && !request.statistic.empty()) {
    throw io::InputError({"--statistic"}, "",
                         fmt::format("'{}' applies to robust tuning over a campaign's samples: "
                                     "add --campaign FILE, or leave --statistic out (the "
                                     "nominal tuning has one run per evaluation)",
                                     request.statistic));
  }
  TuneResult result;
  try {
    if (!request.campaign.empty() && !request.config.empty()) {
      throw io::InputError({"--config"}, "",
                           "--config and --campaign exclude each other (a campaign file names "
                           "its own base scenario)");
    }
    if (!request.campaign.empty()) {
      tune_over_campaign(request, result);
      if (result.tuned.empty()) {
        throw io::InputError({"--controller"}, "",
                             fmt::format("the campaign {} has no controller of type '{}'",
                                         request.campaign.string(), request.controller));
      }
    } else if (!request.controller.empty() || !request.config.empty()) {
      if (request.controller.empty()) {
        throw io::InputError(
            {"--controller"}, "",
            "--config needs --controller TYPE (valid: " +
                fmt::format("{}", fmt::join(control::controller_type_names(), ", ")) + ")");
      }
      tune_on_scenario(request, result);
    } else {
      tune_nominal(request, result);
    }
  } catch (const std::invalid_argument& e) {
    throw io::InputError({}, "", e.what());
  }
  std::vector<control::ControllerConfig> gains;
  for (const auto& t : result.tuned) gains.push_back(t.gains);
  const std::filesystem::path& out = request.out;
  try {
    if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  } catch (const std::filesystem::filesystem_error& e) {
    throw io::OutputError(e.what());
  }
  io::AtomicFileSet files;
  {
    std::ofstream file(files.add(out));
    file << analysis::gains_json(gains);
    if (!file) throw io::OutputError("cannot write " + out.string());
  }
  files.commit();
  result.gains_file = out;
  return result;
}

}  // namespace hydrosteer::app
