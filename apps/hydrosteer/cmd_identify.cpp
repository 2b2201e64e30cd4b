// `hydrosteer identify` and `hydrosteer identify validate` (app::identify, app::validate_model):
// a model of a rig from its log, and that model replayed on another log
// (docs/identification.md); the pipelines draw the figures (python/plot_identification.py).
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "hydrosteer/app/identify.hpp"
#include "hydrosteer/io/error.hpp"
#include "script_options.hpp"

namespace hydrosteer::cli {

namespace {

struct IdentifyOptions {
  app::IdentifyRequest request;
  std::string log, out = "out/identify";
  std::vector<std::string> sets, frees;
  bool no_figures = false;
};

struct ValidateOptions {
  app::ValidateRequest request;
  std::string log, out = "out/validate";
  std::vector<std::string> sets;
  bool no_figures = false;
};

/// Prints a pipeline's warnings (stderr) and text (stdout) and ends with its code.
template <class Result>
void report(const Result& result) {
  for (const auto& w : result.warnings) std::cerr << w << "\n";
  std::cout << result.text;
  finish(result.exit_code);
}

}  // namespace

void register_identify(CLI::App& app) {
  auto o = std::make_shared<IdentifyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "identify",
      "Estimate a rig's parameters from its log (multiple-shooting prediction-error fit, "
      "docs/identification.md): DIR/identified.toml (the rig file with the estimates), "
      "DIR/identification.json (estimates, 95 % intervals, correlations, fits, findings), "
      "DIR/fit.csv, DIR/fit.png and DIR/fit.svg.");
  cmd->add_option("--log", o->log, "The rig's log (CSV, columns as [identify.columns] says)");
  cmd->add_option("--rig", o->request.rig, "The rig file: a scenario with an [identify] table");
  cmd->add_option("--out", o->out, "Output directory (created if missing)")->capture_default_str();
  cmd->add_option("--set", o->sets, "KEY=VALUE: set a key of the rig file, as for simulate")
      ->take_all();
  cmd->add_option("--free", o->frees,
                  "KEY or KEY=LO:HI: estimate this key as well, within LO:HI or its default "
                  "interval (overrides the rig file's [identify.free])")
      ->take_all();
  cmd->add_option("--threads", o->request.settings.threads, "Threads of the least squares")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  cmd->add_flag("--no-figures", o->no_figures, "Write the data only; do not draw fit.png/.svg");
  add_python_options(cmd, o->request.scripts);
  cmd->require_subcommand(0, 1);
  cmd->footer(app::exit_code_help());
  cmd->callback([cmd, o] {
    if (!cmd->get_subcommands().empty()) return;  // `identify validate` ran instead
    const auto result = call_pipeline([&] {
      if (o->log.empty() || o->request.rig.empty()) {
        throw io::InputError({"identify"}, "", "needs --log LOG and --rig RIG.toml");
      }
      app::IdentifyRequest& request = o->request;
      request.log = o->log;
      request.out_dir = o->out;
      request.figures = !o->no_figures;
      request.overrides = parse_overrides(o->sets);
      for (const auto& f : o->frees) request.overrides.push_back(app::free_override(f));
      return app::identify(request);
    });
    report(result);
  });

  auto v = std::make_shared<ValidateOptions>();
  CLI::App* validate = cmd->add_subcommand(
      "validate",
      "Replay another log's experiment on a model (identified.toml, as its [identify] table "
      "says) and write DIR/validation.json (fit_percent of position, tracking_error, "
      "pressure1, pressure2 and load_pressure, with the noise caps), DIR/validation.csv and "
      "DIR/validation.png/.svg.");
  validate->add_option("--model", v->request.model, "The model: identify's identified.toml")
      ->required();
  validate->add_option("--log", v->log, "Another log of the rig")->required();
  validate->add_option("--out", v->out, "Output directory (created if missing)")
      ->capture_default_str();
  validate->add_option("--set", v->sets, "KEY=VALUE: set a key of the model")->take_all();
  validate->add_flag("--no-figures", v->no_figures, "Write the data only");
  add_python_options(validate, v->request.scripts);
  validate->footer(app::exit_code_help());
  validate->callback([v] {
    const auto result = call_pipeline([&] {
      app::ValidateRequest& request = v->request;
      request.log = v->log;
      request.out_dir = v->out;
      request.figures = !v->no_figures;
      request.overrides = parse_overrides(v->sets);
      return app::validate_model(request);
    });
    report(result);
  });
}

}  // namespace hydrosteer::cli
