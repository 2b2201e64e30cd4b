// `hydrosteer campaign report DIR`: the markdown report and figures of a campaign database
// (ECDFs, failure rates with Wilson intervals, Spearman sensitivity as tornado charts, the
// worst runs with their replay commands), drawn by python/campaign_report.py through
// app::campaign_report. The statistics are documented in docs/campaigns.md ("The report and
// its statistics"), the command in docs/cli.md.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "hydrosteer/app/campaign.hpp"
#include "script_options.hpp"

namespace hydrosteer::cli {

void register_campaign_report(CLI::App& app) {
  CLI::App* campaign = app.get_subcommand("campaign");
  auto r = std::make_shared<app::CampaignReportRequest>();
  CLI::App* cmd = campaign->add_subcommand(
      "report",
      "Write DIR/report.md (or --out) and its figures from DIR/campaign.sqlite: the ECDF of "
      "every metric per controller, failure rates with Wilson 95 % intervals, the Spearman "
      "rank correlation of each metric with each sampled parameter (tornado charts), and the "
      "worst runs with their replay commands. Reads a running campaign as far as committed.");
  cmd->add_option("DIR", r->dir, "Output directory of `hydrosteer campaign`")->required();
  cmd->add_option("--out", r->out,
                  "Markdown file (default DIR/report.md); the figures <stem>_ecdf.png, "
                  "<stem>_failures.png, <stem>_sensitivity.png go next to it");
  cmd->add_option("--threshold", r->thresholds,
                  "METRIC=VALUE: a completed run whose METRIC exceeds VALUE (or is not finite) "
                  "counts as a failure, e.g. after_transient_rmse_m=0.001 (repeatable)")
      ->allow_extra_args(false);
  cmd->add_option("--worst", r->worst, "How many of the worst runs to list")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cmd->add_flag("--svg", r->svg, "Write each figure as .svg too");
  add_python_options(cmd, r->scripts);
  cmd->footer(app::exit_code_help());
  cmd->callback([r] {
    const app::CampaignReportResult result = call_pipeline(
        [&] { return app::campaign_report(*r); }, "hydrosteer campaign report: ");
    if (result.code == ExitCode::kInternalError) {
      std::cerr << script_failure_text("campaign report", r->scripts, result.script.string(),
                                       result.script_status);
    }
    finish(result.code);
  });
}

}  // namespace hydrosteer::cli
