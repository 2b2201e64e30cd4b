// `hydrosteer campaign report DIR`: the markdown report and figures of a campaign database
// (ECDFs, failure rates with Wilson intervals, Spearman sensitivity as tornado charts, the
// worst runs with their replay commands), drawn by python/campaign_report.py. The statistics
// are documented in docs/campaigns.md ("The report and its statistics"), the command in
// docs/cli.md.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "python_script.hpp"

namespace hydrosteer::cli {

namespace {

constexpr const char* kScript = "campaign_report.py";
constexpr const char* kDatabase = "campaign.sqlite";  // the store's file in DIR

struct ReportOptions {
  std::string dir;
  std::string out;  ///< empty: DIR/report.md
  std::vector<std::string> thresholds;
  int worst = 10;
  bool svg = false;
  PythonScripts scripts;
};

}  // namespace

void register_campaign_report(CLI::App& app) {
  CLI::App* campaign = app.get_subcommand("campaign");
  auto o = std::make_shared<ReportOptions>();
  CLI::App* cmd = campaign->add_subcommand(
      "report",
      "Write DIR/report.md (or --out) and its figures from DIR/campaign.sqlite: the ECDF of "
      "every metric per controller, failure rates with Wilson 95 % intervals, the Spearman "
      "rank correlation of each metric with each sampled parameter (tornado charts), and the "
      "worst runs with their replay commands. Reads a running campaign as far as committed.");
  cmd->add_option("DIR", o->dir, "Output directory of `hydrosteer campaign`")->required();
  cmd->add_option("--out", o->out,
                  "Markdown file (default DIR/report.md); the figures <stem>_ecdf.png, "
                  "<stem>_failures.png, <stem>_sensitivity.png go next to it");
  cmd->add_option("--threshold", o->thresholds,
                  "METRIC=VALUE: a completed run whose METRIC exceeds VALUE (or is not finite) "
                  "counts as a failure, e.g. after_transient_rmse_m=0.001 (repeatable)")
      ->allow_extra_args(false);
  cmd->add_option("--worst", o->worst, "How many of the worst runs to list")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cmd->add_flag("--svg", o->svg, "Write each figure as .svg too");
  add_python_options(cmd, o->scripts);
  cmd->footer(kExitCodeHelp);
  cmd->callback([o] {
    const std::filesystem::path dir(o->dir);
    if (!std::filesystem::is_directory(dir)) {
      std::cerr << "hydrosteer campaign report: " << o->dir << " is not a directory\n";
      finish(kExitInvalidInput);
    }
    if (!std::filesystem::is_regular_file(dir / kDatabase)) {
      std::cerr << "hydrosteer campaign report: " << o->dir << " has no " << kDatabase
                << " (not the output directory of `hydrosteer campaign`)\n";
      finish(kExitInvalidInput);
    }
    std::vector<std::string> args{o->dir, "--worst", std::to_string(o->worst)};
    if (!o->out.empty()) args.insert(args.end(), {"--out", o->out});
    for (const auto& t : o->thresholds) args.insert(args.end(), {"--threshold", t});
    if (o->svg) args.emplace_back("--svg");
    run_script_or_finish("campaign report", kScript, o->scripts, args);
  });
}

}  // namespace hydrosteer::cli
