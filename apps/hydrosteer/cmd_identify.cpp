// `hydrosteer identify` and `hydrosteer identify validate`: a model of a rig from its log, and
// that model replayed on another log (docs/identification.md); the figures are drawn by
// python/plot_identification.py.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "hydrosteer/app/identify.hpp"
#include "python_script.hpp"

namespace hydrosteer::cli {

namespace {

struct IdentifyOptions {
  std::string log, rig, out = "out/identify";
  std::vector<std::string> sets, frees;
  int threads = 2;
  PythonScripts scripts;
};

struct ValidateOptions {
  std::string model, log, out = "out/validate";
  std::vector<std::string> sets;
  PythonScripts scripts;
};

/// Runs `pipeline`, prints its text and warnings, then draws `figure` of `dir` when the
/// pipeline wrote its files; ends the command with the pipeline's code.
template <class Pipeline>
void run_and_draw(const char* command, Pipeline&& pipeline, const PythonScripts& scripts,
                  const char* figure, const std::string& dir) {
  int code = kExitOk;
  bool wrote = false;
  try {
    const auto result = pipeline();
    for (const auto& w : result.warnings) std::cerr << w << "\n";
    std::cout << result.text;
    code = app::exit_status(result.exit_code);
    wrote = !result.files.empty();
  } catch (const std::exception& e) {
    const app::ExitCode failure = app::exit_code_for(e);
    std::cerr << (failure == app::ExitCode::kInvalidInput ? "error: " : "internal error: ")
              << e.what() << "\n";
    finish(app::exit_status(failure));
  }
  if (wrote) run_script_or_finish(command, "plot_identification.py", scripts, {figure, dir});
  finish(code);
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
  cmd->add_option("--rig", o->rig, "The rig file: a scenario with an [identify] table");
  cmd->add_option("--out", o->out, "Output directory (created if missing)")->capture_default_str();
  cmd->add_option("--set", o->sets, "KEY=VALUE: set a key of the rig file, as for simulate")
      ->take_all();
  cmd->add_option("--free", o->frees,
                  "KEY or KEY=LO:HI: estimate this key as well, within LO:HI or its default "
                  "interval (overrides the rig file's [identify.free])")
      ->take_all();
  cmd->add_option("--threads", o->threads, "Threads of the least squares")->capture_default_str();
  add_python_options(cmd, o->scripts);
  cmd->require_subcommand(0, 1);
  cmd->footer(kExitCodeHelp);
  cmd->callback([cmd, o] {
    if (!cmd->get_subcommands().empty()) return;  // `identify validate` ran instead
    run_and_draw("identify", [o] {
      if (o->log.empty() || o->rig.empty()) {
        throw io::InputError({"identify"}, "", "needs --log LOG and --rig RIG.toml");
      }
      app::IdentifyRequest request;
      request.log = o->log;
      request.rig = o->rig;
      request.out_dir = o->out;
      request.overrides = parse_overrides(o->sets);
      for (const auto& f : o->frees) request.overrides.push_back(app::free_override(f));
      request.settings.threads = o->threads;
      return app::identify(request);
    }, o->scripts, "fit", o->out);
  });

  auto v = std::make_shared<ValidateOptions>();
  CLI::App* validate = cmd->add_subcommand(
      "validate",
      "Replay another log's experiment on a model (identified.toml, as its [identify] table "
      "says) and write DIR/validation.json (fit_percent of position, tracking_error, "
      "pressure1, pressure2 and load_pressure, with the noise caps), DIR/validation.csv and "
      "DIR/validation.png.");
  validate->add_option("--model", v->model, "The model: identify's identified.toml")->required();
  validate->add_option("--log", v->log, "Another log of the rig")->required();
  validate->add_option("--out", v->out, "Output directory (created if missing)")
      ->capture_default_str();
  validate->add_option("--set", v->sets, "KEY=VALUE: set a key of the model")->take_all();
  add_python_options(validate, v->scripts);
  validate->footer(kExitCodeHelp);
  validate->callback([v] {
    run_and_draw("identify validate", [v] {
      app::ValidateRequest request;
      request.model = v->model;
      request.log = v->log;
      request.out_dir = v->out;
      request.overrides = parse_overrides(v->sets);
      return app::validate_model(request);
    }, v->scripts, "validation", v->out);
  });
}

}  // namespace hydrosteer::cli
