// `hydrosteer campaign`: Monte Carlo, sweeps and Latin hypercubes over a base scenario, stored
// in DIR/campaign.sqlite (app::run_campaign; docs/campaigns.md). `campaign replay` and
// `campaign report` register themselves on the subcommand this file creates
// (cmd_campaign_replay.cpp, cmd_campaign_report.cpp), as `check gains` does on `check`.
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "campaign_progress.hpp"
#include "commands.hpp"
#include "hydrosteer/app/campaign.hpp"
#include "stop_signals.hpp"

namespace hydrosteer::cli {
namespace {

struct CampaignOptions {
  app::CampaignRequest request;
  bool quiet = false;
};

void run_command(CampaignOptions& o) {
  app::CampaignRequest& r = o.request;
  r.stop = &stop_requested();
  r.on_start = [](const app::CampaignStart& s) {
    std::printf("campaign   %s: %zu runs (%zu samples x %zu controllers), %zu stored already%s\n",
                s.name.c_str(), s.runs, s.samples, s.controllers, s.stored_before,
                s.ranks > 0 ? fmt::format("; {} MPI ranks", s.ranks).c_str() : "");
    std::fflush(stdout);
  };
  r.on_abort = [](const std::string& m) { std::fprintf(stderr, "\nerror: %s\n", m.c_str()); };
  app::CampaignResult result;
  {
    const StopOnSignals signals;
    CampaignProgressPrinter printer(o.quiet);
    r.progress = [&printer](std::size_t s, std::size_t t, std::size_t n, double e) {
      printer(s, t, n, e);
    };
    result = call_pipeline([&] { return app::run_campaign(r); });
  }
  if (!result.root) return finish(result.code);  // rank 0 stores and reports
  const auto& e = result.engine;
  const double rate = result.elapsed_s > 0 ? static_cast<double>(e.stored_now) / result.elapsed_s : 0;
  std::printf("stored     %zu runs now (%zu of %zu in the database) in %.3g s%s\n", e.stored_now,
              e.stored_total, result.start.runs, result.elapsed_s,
              e.stored_now > 0 && rate > 0 ? fmt::format(", {:.0f} runs/s", rate).c_str() : "");
  std::printf("database   %s\n", result.database.c_str());
  if (result.code == ExitCode::kInterrupted) {
    std::fprintf(stderr,
                 "interrupted: %zu of %zu runs stored; continue with `hydrosteer campaign "
                 "--resume --out %s`\n",
                 e.stored_total, result.start.runs, r.out_dir.c_str());
  }
  finish(result.code);
}

}  // namespace

void register_campaign(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "campaign", "Run a campaign of many runs (Monte Carlo, grid, Latin hypercube) into "
                  "DIR/campaign.sqlite; `campaign replay` and `campaign report` read it back");
  cmd->footer(fmt::format("{} An interrupted campaign (SIGINT, SIGTERM) stores the batch in "
                          "flight and exits with {}; --resume continues it.",
                          app::exit_code_help(), app::exit_status(ExitCode::kInterrupted)));
  cmd->require_subcommand(0, 1);
  auto o = std::make_shared<CampaignOptions>();
  app::CampaignRequest& r = o->request;
  cmd->add_option("--config", r.config, "Campaign file (TOML; docs/campaigns.md)");
  cmd->add_option("--out", r.out_dir, "Output directory (gets campaign.sqlite)");
  cmd->add_option("--runs", r.runs,
                  "Random draws per grid point: replaces the file's [campaign] runs")
      ->check(whole_number(1, 100'000'000));
  cmd->add_option("--threads", r.threads, "Worker threads (0: one per hardware thread)")
      ->check(whole_number(0, 1024));
  cmd->add_option("--batch", r.batch, "Runs per database transaction (0: 64 per thread)")
      ->check(whole_number(0, 1'000'000));
  cmd->add_flag("--resume", r.resume,
                "Continue the campaign in --out (its stored config unless --config is given, "
                "which must then resolve to the same campaign)");
  cmd->add_flag("--quiet", o->quiet, "No progress output");
  cmd->callback([cmd, o] {
    if (!cmd->get_subcommands().empty()) return;  // `campaign replay|report` ran instead
    run_command(*o);
  });
}

}  // namespace hydrosteer::cli
