// hydrosteer command line. This file only wires the subcommands: each lives in its own
// cmd_<name>.cpp exposing register_<name>(CLI::App&). To add one, add its file to
// CMakeLists.txt and one register line below (keep this a plain list).
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "commands.hpp"
#include "hydrosteer/version.hpp"

int main(int argc, char** argv) {
  using hydrosteer::app::ExitCode;
  using hydrosteer::app::exit_status;
  CLI::App app{"hydrosteer: electro-hydraulic servo position control toolkit (Ji & Liu 2021 DCM)"};
  app.require_subcommand(1);
  app.footer(hydrosteer::app::exit_code_help());
  // `hydrosteer --version`: the release and the commit the binary was built from (exit 0).
  app.set_version_flag("--version", fmt::format("hydrosteer {} (commit {})", hydrosteer::version(),
                                                hydrosteer::git_commit()));

  hydrosteer::cli::register_simulate(app);
  hydrosteer::cli::register_check(app);  // before any `check <sub>` registration
  hydrosteer::cli::register_check_gains(app);
  hydrosteer::cli::register_params(app);
  hydrosteer::cli::register_tune(app);
  hydrosteer::cli::register_reproduce(app);
  hydrosteer::cli::register_keygen(app);
  hydrosteer::cli::register_plant_server(app);
  hydrosteer::cli::register_run(app);
  hydrosteer::cli::register_ctl(app);
  hydrosteer::cli::register_plot(app);
  hydrosteer::cli::register_compare(app);
  hydrosteer::cli::register_freqresp(app);
  hydrosteer::cli::register_campaign(app);  // before any `campaign <sub>` registration
  hydrosteer::cli::register_campaign_replay(app);
  hydrosteer::cli::register_campaign_report(app);
  hydrosteer::cli::register_identify(app);  // `identify` and `identify validate`
  hydrosteer::cli::register_excite(app);

  if (const std::string refusal = hydrosteer::cli::unknown_subcommand(app, argc, argv);
      !refusal.empty()) {
    std::cerr << refusal << "\n";
    return exit_status(ExitCode::kInvalidInput);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a subcommand's own result
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help or the parse error
    return exit_status(code == 0 ? ExitCode::kOk : ExitCode::kInvalidInput);
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return exit_status(ExitCode::kInternalError);
  }
  return exit_status(ExitCode::kOk);
}
