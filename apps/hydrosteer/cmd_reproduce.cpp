// `hydrosteer reproduce`: the paper's Section 4 on the simulated rig, end to end. Tunes the
// three controllers with equal budgets (or reads --gains), runs every controller on every
// experiment and the sensitivity study (analysis/reproduction.hpp), writes traces, metrics
// and gains under DIR, then draws the figures and DIR/report.md with python/make_report.py.
// The last line on stdout is the report's path.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include <fmt/format.h>

#include "commands.hpp"
#include "hydrosteer/analysis/cutting_load.hpp"
#include "hydrosteer/analysis/paper_scenarios.hpp"
#include "hydrosteer/analysis/reproduction.hpp"
#include "hydrosteer/app/uncertainty.hpp"
#include "hydrosteer/io/atomic_file.hpp"
#include "hydrosteer/io/csv_reader.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/gains_file.hpp"
#include "hydrosteer/io/input_file.hpp"
#include "hydrosteer/io/scenario_toml.hpp"
#include "hydrosteer/io/trace_writers.hpp"
#include "hydrosteer/version.hpp"
#include "progress_bar.hpp"
#include "python_script.hpp"
#include "script_path.hpp"

namespace hydrosteer::cli {

namespace {

struct ReproduceOptions {
  std::string out = "out/reproduce";
  std::string gains;
  std::string cutting_load;
  PythonScripts scripts;
  int evaluations = 300;
  std::uint64_t seed = 1;
  int threads = 0;
  bool quick = false;
  bool no_report = false;
  bool quiet = false;
  std::string export_scenarios;
  std::string uncertainty;  ///< U's campaign file; empty: the shipped one
  bool no_uncertainty = false;
};

/// Shortest round-trip form, as the io CSV writer does.
std::string csv_number(double x) { return fmt::format("{}", x); }

/// The cutting-load record as the CSV that scenarios/paper_4_2_4_prototype.toml reads.
void write_cutting_load_csv(std::ostream& out, const sim::SampledForce& load) {
  out << "time_s," << analysis::kCuttingLoadColumn << "\n";
  for (std::size_t k = 0; k < load.forces_N.size(); ++k) {
    out << csv_number(static_cast<double>(k) * load.sample_period_s) << ','
        << csv_number(load.forces_N[k]) << '\n';
  }
}

}  // namespace

void register_reproduce(CLI::App& app) {
  auto o = std::make_shared<ReproduceOptions>();
  CLI::App* cmd = app.add_subcommand(
      "reproduce",
      "Rerun the paper's experiments (4.2.1-4.2.4) with PID, ABC and ABSMC-DO: equal-budget "
      "tuning on the nominal scenario, tuned and printed gains on every scenario, a "
      "sensitivity study of unmodelled rig effects; then every controller (PID, PID+FF, ABC, "
      "ABSMC-DO, ARC-LESO) tuned and compared on the realistic rig on fresh seeds; writes "
      "traces (CSV, MAT), metrics.json, "
      "gains_tuned.json, figures and DIR/report.md (docs/experiments.md).");
  cmd->add_option("--out", o->out, "Output directory")->capture_default_str();
  cmd->add_option("--gains", o->gains,
                  "Tuned gains (JSON from `hydrosteer tune`): skip tuning and use these");
  cmd->add_option("--cutting-load", o->cutting_load,
                  "CSV with a force_N column (1 kHz) replacing the synthesised prototype record");
  cmd->add_option("--evaluations", o->evaluations, "Tuning budget per controller")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the tuning")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_flag("--quick", o->quick,
                "Smoke test: 2 s runs and a budget of 6 evaluations (unless --evaluations)");
  cmd->add_flag("--no-report", o->no_report, "Write the data only; do not run the plotting");
  add_python_options(cmd, o->scripts);
  cmd->add_flag("--quiet", o->quiet, "No progress bar");
  cmd->add_option("--uncertainty", o->uncertainty,
                  "The uncertainty set U as a campaign file (default: the shipped "
                  "scenarios/campaigns/realistic_uncertainty.toml): every controller tuned on "
                  "its draws, judged on 200 other draws x 3 seeds (docs/experiments.md)");
  cmd->add_flag("--no-uncertainty", o->no_uncertainty, "Skip the comparison over U");
  cmd->add_option("--export-scenarios", o->export_scenarios,
                  "Write the four paper scenarios, their realistic-rig versions and the base of "
                  "the uncertainty set U as TOML (and the cutting-load CSV) into this directory and stop (how scenarios/paper_*.toml "
                  "and scenarios/realistic_*.toml were made)");
  cmd->footer(kExitCodeHelp);
  cmd->callback([o, cmd] {
    if (!o->export_scenarios.empty()) {
      try {
        const std::filesystem::path to(o->export_scenarios);
        std::filesystem::create_directories(to);
        io::AtomicFileSet files;
        for (const auto e : analysis::kPaperExperiments) {
          for (const sim::Scenario& s :
               {analysis::paper_scenario(e), analysis::realistic_scenario(e)}) {
            std::ofstream f(files.add(to / (s.name + ".toml")));
            f << io::scenario_to_toml(s);
            if (!f) throw io::OutputError("cannot write " + s.name + ".toml");
          }
        }
        {
          // The base of the uncertainty set U (scenarios/campaigns/realistic_uncertainty.toml).
          const sim::Scenario u = analysis::realistic_uncertainty_base();
          std::ofstream f(files.add(to / (u.name + ".toml")));
          f << io::scenario_to_toml(u);
          if (!f) throw io::OutputError("cannot write " + u.name + ".toml");
        }
        std::ofstream f(files.add(to / analysis::kCuttingLoadFileName));
        write_cutting_load_csv(f, analysis::synthesise_cutting_load());
        if (!f) throw io::OutputError("cannot write the cutting load");
        files.commit();
      } catch (const std::exception& error) {
        std::cerr << "hydrosteer reproduce: " << error.what() << "\n";
        finish(kExitInvalidInput);
      }
      std::cout << o->export_scenarios << "\n";
      return;
    }
    const std::filesystem::path dir(o->out);
    analysis::ReproductionSettings settings;
    settings.quick = o->quick;
    settings.tuning.evaluations =
        (o->quick && cmd->count("--evaluations") == 0) ? 6 : o->evaluations;
    settings.tuning.seed = o->seed;
    settings.threads = o->threads;
    analysis::ReproductionInputs inputs;
    std::filesystem::path report_script;
    try {
      // Located before the experiments run, so a missing script costs no tuning time.
      if (!o->no_report) report_script = script_path("make_report.py", o->scripts.dir);
      if (!o->gains.empty()) {
        settings.given_gains = io::load_gains_file(o->gains, analysis::kPaperControlPeriod_s);
      }
      if (o->cutting_load.empty()) {
        inputs.cutting_load = analysis::synthesise_cutting_load();
        inputs.cutting_load_path = (dir / "inputs" / analysis::kCuttingLoadFileName).string();
      } else {
        inputs.cutting_load.sample_period_s = analysis::kPaperControlPeriod_s;
        inputs.cutting_load.forces_N =
            io::read_csv_column(o->cutting_load, analysis::kCuttingLoadColumn);
        inputs.cutting_load_path = o->cutting_load;
      }
    } catch (const std::exception& error) {
      std::cerr << "hydrosteer reproduce: " << error.what() << "\n";
      finish(kExitInvalidInput);
    }

    analysis::Reproduction result;
    {
      ProgressBar bar(!o->quiet);
      try {
        result = analysis::reproduce(settings, inputs, [&](const std::string& stage, int done,
                                                           int total) {
          bar.update(stage, done, total);
        });
      } catch (const std::invalid_argument& error) {
        bar.finish();
        std::cerr << "hydrosteer reproduce: " << error.what() << "\n";
        finish(kExitInvalidInput);
      }
      if (!o->no_uncertainty) {
        try {
          app::UncertaintyRequest request;
          request.campaign = o->uncertainty.empty()
                                 ? script_dir().parent_path() / "scenarios" /
                                       std::string(app::kUncertaintyCampaign)
                                 : std::filesystem::path(o->uncertainty);
          request.quick = o->quick;
          request.settings.threads = o->threads;
          app::UncertaintyResult u = app::compare_over_uncertainty(
              request, [&](const std::string& stage, int done, int total) {
                bar.update(stage, done, total);
              });
          result.uncertainty = std::move(u.comparison);
          result.uncertainty_changes = std::move(u.changes);
          result.uncertainty_parameter_keys = std::move(u.parameter_keys);
        } catch (const std::exception& error) {
          bar.finish();
          std::cerr << "hydrosteer reproduce: " << error.what() << "\n";
          finish(kExitInvalidInput);
        }
      }
    }

    // Files: traces of every run (CSV and MAT for tuned gains, MAT for the paper's gains),
    // each run's true compound disturbance, metrics.json, gains_tuned.json, the cutting load.
    const auto stem = [&](const analysis::ScenarioRun& run) {
      const auto& c = result.controllers[run.controller];
      std::string label = c.label;
      for (char& ch : label) ch = ch == '-' ? '_' : static_cast<char>(std::tolower(ch));
      return fmt::format("{}__{}__{}", result.experiments[run.scenario].scenario().name, label,
                         c.gains_source);
    };
    try {
      std::filesystem::create_directories(dir / "traces");
      std::filesystem::create_directories(dir / "inputs");
      io::AtomicFileSet files;
      for (const auto& run : result.runs) {
        if (!run.outcome.trace) continue;
        const std::string name = stem(run);
        const bool tuned = result.controllers[run.controller].gains_source == "tuned";
        if (tuned) io::write_trace_csv(files.add(dir / "traces" / (name + ".csv")), *run.outcome.trace);
        io::write_trace_mat(files.add(dir / "traces" / (name + ".mat")), *run.outcome.trace);
        std::ofstream d(files.add(dir / "traces" / (name + "_compound_disturbance.csv")));
        d << "time_s,compound_disturbance_m_per_s3\n";
        const auto time = run.outcome.trace->column("time_s");
        for (std::size_t k = 0; k < time.size(); ++k) {
          d << csv_number(time[k]) << ',' << csv_number(run.outcome.compound_disturbance_m_per_s3[k])
            << '\n';
        }
        if (!d) throw io::OutputError("cannot write " + name + "_compound_disturbance.csv");
      }
      if (result.uncertainty) {
        result.uncertainty_worst_replays =
            app::write_uncertainty_replays(*result.uncertainty, dir, files);
      }
      {
        std::ofstream m(files.add(dir / "metrics.json"));
        m << analysis::reproduction_json(result, stem) << "\n";
        if (!m) throw io::OutputError("cannot write metrics.json");
      }
      {
        std::vector<control::ControllerConfig> tuned;
        for (const auto& c : result.controllers) {
          if (c.gains_source == "tuned") tuned.push_back(c.config);
        }
        std::ofstream g(files.add(dir / "gains_tuned.json"));
        g << analysis::gains_json(tuned);
        if (!g) throw io::OutputError("cannot write gains_tuned.json");
      }
      if (o->cutting_load.empty()) {
        std::ofstream f(files.add(dir / "inputs" / analysis::kCuttingLoadFileName));
        write_cutting_load_csv(f, inputs.cutting_load);
        if (!f) throw io::OutputError("cannot write the cutting load");
      }
      files.commit();
    } catch (const std::exception& error) {
      std::cerr << "hydrosteer reproduce: " << error.what() << "\n";
      finish(kExitInvalidInput);
    }

    int failed = 0;
    for (const auto& run : result.runs) failed += run.outcome.result.ok() ? 0 : 1;
    if (failed > 0) {
      std::cerr << fmt::format("hydrosteer reproduce: {} of {} runs did not complete (see "
                               "metrics.json and the report)\n",
                               failed, result.runs.size());
    }
    if (o->no_report) {
      std::cout << (dir / "metrics.json").string() << "\n";
      return;
    }
    // The version and commit go to the report too (metrics.json does not record them).
    const std::vector<std::string> args{dir.string(), "--hydrosteer-version",
                                        std::string(hydrosteer::version()), "--commit",
                                        std::string(hydrosteer::git_commit())};
    if (run_python_script(o->scripts.python, report_script, args) != 0) {
      std::cerr << "hydrosteer reproduce: the report script failed: " << o->scripts.python << " "
                << report_script.string() << " " << dir.string() << "\n";
      finish(kExitRunFailed);
    }
    std::cout << (dir / "report.md").string() << "\n";
  });
}

}  // namespace hydrosteer::cli
