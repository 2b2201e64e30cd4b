// `hydrosteer tune`: the fair-comparison tuning on its own (app::tune): PID, ABC and ABSMC-DO
// with the same budget on the nominal scenario, or a campaign's controllers on its samples;
// the gains go to a JSON file that `hydrosteer reproduce --gains FILE` reads.
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "hydrosteer/app/tune.hpp"
#include "progress_bar.hpp"

namespace hydrosteer::cli {

namespace {
struct TuneOptions {
  app::TuneRequest request;
  bool quiet = false;
};
}  // namespace

void register_tune(CLI::App& app) {
  auto o = std::make_shared<TuneOptions>();
  app::TuneRequest& r = o->request;
  CLI::App* cmd = app.add_subcommand(
      "tune",
      "Tune PID, ABC and ABSMC-DO with the same budget of cost evaluations on the nominal "
      "scenario (paper 4.2.1), or one --controller (ARC-LESO included) on --config or over a "
      "--campaign: Latin hypercube + NLopt Subplex over log-scaled gain bounds, "
      "cost = RMSE after 0.5 s with small chattering/saturation penalties "
      "(docs/experiments.md). Writes the gains as JSON for `reproduce --gains`.");
  cmd->add_option("--out", r.out, "Gains file to write (JSON)")->capture_default_str();
  cmd->add_option("--evaluations", r.evaluations, "Cost evaluations per controller (budget)")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", r.seed, "Seed of the optimiser's exploration")->capture_default_str();
  cmd->add_option("--threads", r.threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_option("--duration", r.duration_s, "Length of each tuning run, s")
      ->check(CLI::Range(0.5, 60.0))
      ->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "No progress bar");
  cmd->add_option("--campaign", r.campaign,
                  "Robust tuning: tune each controller of this campaign file on all its samples "
                  "(fixed: common random numbers) for --statistic of the cost "
                  "(docs/campaigns.md)");
  cmd->add_option("--config", r.config,
                  "Tune on this scenario (file or built-in name) instead of the nominal one; "
                  "needs --controller");
  cmd->add_option("--controller", r.controller,
                  "Tune only this controller type (e.g. pid or arc-leso): on "
                  "--config, on the nominal scenario, or the --campaign's controllers of it");
  cmd->add_option("--statistic", r.statistic,
                  "Only with --campaign: the statistic of the per-run cost to minimise "
                  "(default mean)")
      ->check(CLI::IsMember({"mean", "p95", "max"}));
  cmd->footer(app::exit_code_help());
  cmd->callback([o] {
    app::TuneResult result;
    {
      ProgressBar bar(!o->quiet);
      o->request.progress = [&bar](const std::string& stage, int done, int total) {
        bar.update(stage, done, total);
      };
      result = call_pipeline([&] { return app::tune(o->request); });
    }
    const std::string& statistic = o->request.statistic;
    const std::string cost = o->request.campaign.empty() ? "cost "
                             : (statistic.empty() ? std::string("mean") : statistic) + " cost ";
    for (std::size_t i = 0; i < result.tuned.size(); ++i) {
      const auto& t = result.tuned[i];
      std::cout << fmt::format("{:<9} start {}{:.4e} m -> tuned {:.4e} m ({} evaluations)\n",
                               result.labels[i], cost, t.start_cost, t.search.best_cost,
                               t.search.evaluations);
      if (t.clamped.empty()) continue;
      std::cout << fmt::format("{:<9} start = the starting gains clamped into the search box:",
                               "");
      for (const auto& c : t.clamped) {
        std::cout << fmt::format(" {} {:g} -> {:g}", c.key, c.value, c.clamped);
      }
      std::cout << "\n";
    }
    std::cout << result.gains_file.string() << "\n";
  });
}

}  // namespace hydrosteer::cli
