// `hydrosteer excite`: an identification experiment for a rig, as a scenario `run` executes
// and whose trace.csv `identify` reads (docs/identification.md, "Excitation").
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "hydrosteer/app/identify.hpp"

namespace hydrosteer::cli {

namespace {
struct ExciteOptions {
  std::string rig, out = "excitation.toml";
  std::vector<std::string> sets;
  identify::ExcitationSettings settings;
};
}  // namespace

void register_excite(CLI::App& app) {
  auto o = std::make_shared<ExciteOptions>();
  CLI::App* cmd = app.add_subcommand(
      "excite",
      "Design an identification experiment for a rig: a multisine reference (log-spaced lines, "
      "random phases with a minimised crest factor) for the rig's own loop, scaled so that "
      "the command, the valve, the stroke and the force stay within their limits; written as "
      "a scenario FILE.toml (with its reference FILE.reference.csv) that `run` executes and "
      "whose trace.csv `identify --rig FILE.toml` reads as it is.");
  cmd->add_option("--rig", o->rig, "The rig file: a scenario with [controller] and [identify]")
      ->required();
  cmd->add_option("--duration", o->settings.duration_s, "The experiment's length, s")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "The experiment's scenario file, FILE.toml")->capture_default_str();
  cmd->add_option("--set", o->sets, "KEY=VALUE: set a key of the rig file")->take_all();
  cmd->add_option("--lines", o->settings.lines, "Number of lines")->capture_default_str();
  cmd->add_option("--min-frequency", o->settings.min_frequency_Hz,
                  "Lowest line, Hz (0: two cycles over the duration)");
  cmd->add_option("--max-frequency", o->settings.max_frequency_Hz,
                  "Highest line, Hz (0: twice the spool's natural frequency, at most a tenth "
                  "of the control rate)");
  cmd->add_option("--seed", o->settings.seed, "Seed of the random phases")->capture_default_str();
  cmd->add_option("--utilisation", o->settings.utilisation,
                  "Valve, stroke and force utilisation the amplitude may reach")
      ->check(CLI::Range(0.05, 1.0))
      ->capture_default_str();
  cmd->footer(app::exit_code_help());
  cmd->callback([o] {
    const app::ExciteResult result = call_pipeline([&] {
      app::ExciteRequest request;
      request.rig = o->rig;
      request.out = o->out;
      request.overrides = parse_overrides(o->sets);
      request.settings = o->settings;
      return app::excite(request);
    });
    for (const auto& w : result.warnings) std::cerr << w << "\n";
    std::cout << result.text;
    finish(result.exit_code);
  });
}

}  // namespace hydrosteer::cli
