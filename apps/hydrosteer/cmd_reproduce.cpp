// `hydrosteer reproduce`: the paper's Section 4 on the simulated rig, end to end
// (app::reproduce): tuning, every controller on every experiment, the sensitivity study and the
// realistic comparison, the data under DIR, then the figures and DIR/report.md. The last line
// on stdout is the report's path.
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "hydrosteer/app/reproduce.hpp"
#include "progress_bar.hpp"
#include "script_options.hpp"

namespace hydrosteer::cli {

namespace {
struct ReproduceOptions {
  app::ReproduceRequest request;
  int evaluations = 300;
  bool no_report = false;
  bool quiet = false;
  std::string export_scenarios;
  bool no_uncertainty = false;
};
constexpr std::string_view kPrefix = "hydrosteer reproduce: ";
}  // namespace

void register_reproduce(CLI::App& app) {
  auto o = std::make_shared<ReproduceOptions>();
  app::ReproduceRequest& r = o->request;
  CLI::App* cmd = app.add_subcommand(
      "reproduce",
      "Rerun the paper's experiments (4.2.1-4.2.4) with PID, ABC and ABSMC-DO: equal-budget "
      "tuning on the nominal scenario, tuned and printed gains on every scenario, a "
      "sensitivity study of unmodelled rig effects; then every controller (PID, PID+FF, ABC, "
      "ABSMC-DO, ARC-LESO) tuned and compared on the realistic rig on fresh seeds; writes "
      "traces (CSV, MAT), metrics.json, gains_tuned.json, figures and DIR/report.md "
      "(docs/experiments.md).");
  cmd->add_option("--out", r.out, "Output directory")->capture_default_str();
  cmd->add_option("--gains", r.gains_file,
                  "Tuned gains (JSON from `hydrosteer tune`): skip tuning and use these");
  cmd->add_option("--cutting-load", r.cutting_load,
                  "CSV with a force_N column (1 kHz) replacing the synthesised prototype record");
  CLI::Option* evaluations =
      cmd->add_option("--evaluations", o->evaluations, "Tuning budget per controller")
          ->check(CLI::Range(2, 100000))
          ->capture_default_str();
  cmd->add_option("--seed", r.seed, "Seed of the tuning")->capture_default_str();
  cmd->add_option("--threads", r.threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_flag("--quick", r.quick,
                "Smoke test: 2 s runs and a budget of 6 evaluations (unless --evaluations)");
  cmd->add_flag("--no-report", o->no_report, "Write the data only; do not run the plotting");
  add_python_options(cmd, r.scripts);
  cmd->add_flag("--quiet", o->quiet, "No progress bar");
  cmd->add_option("--uncertainty", r.uncertainty,
                  "The uncertainty set U as a campaign file (default: the shipped "
                  "scenarios/campaigns/realistic_uncertainty.toml): every controller tuned on "
                  "its draws, judged on 200 other draws x 3 seeds (docs/experiments.md)");
  cmd->add_flag("--no-uncertainty", o->no_uncertainty, "Skip the comparison over U");
  cmd->add_option("--export-scenarios", o->export_scenarios,
                  "Write the paper scenarios, their realistic-rig versions and the base of U as "
                  "TOML (and the cutting-load CSV) into this directory and stop (how "
                  "scenarios/paper_*.toml and scenarios/realistic_*.toml were made)");
  cmd->footer(app::exit_code_help());
  cmd->callback([o, evaluations] {
    if (!o->export_scenarios.empty()) {
      call_pipeline([&] { app::export_scenarios(o->export_scenarios); }, kPrefix);
      std::cout << o->export_scenarios << "\n";
      return;
    }
    app::ReproduceRequest& request = o->request;
    if (evaluations->count() > 0) request.evaluations = o->evaluations;
    request.report = !o->no_report;
    request.compare_uncertainty = !o->no_uncertainty;
    app::ReproduceResult result;
    {
      ProgressBar bar(!o->quiet);
      request.progress = [&bar](const std::string& stage, int done, int total) {
        bar.update(stage, done, total);
      };
      result = call_pipeline([&] { return app::reproduce(request); }, kPrefix);
    }
    const std::size_t runs = result.reproduction.runs.size();
    if (result.failed_runs > 0) {
      std::cerr << fmt::format("{}{} of {} runs did not complete (see metrics.json and the "
                               "report)\n", kPrefix, result.failed_runs, runs);
    }
    if (result.code != ExitCode::kOk) {
      std::cerr << fmt::format("{}the report script failed: {} {} {}\n", kPrefix,
                               request.scripts.python, result.report_script.string(),
                               request.out.string());
      finish(result.code);
    }
    std::cout << (o->no_report ? result.metrics : result.report).string() << "\n";
  });
}

}  // namespace hydrosteer::cli
