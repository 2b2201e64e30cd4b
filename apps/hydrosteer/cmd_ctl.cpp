// `hydrosteer ctl`: talk to a running `hydrosteer run --socket PATH`.
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/input_file.hpp"
#include "hydrosteer/rt/control_server.hpp"

namespace hydrosteer::cli {

namespace {
struct CtlOptions {
  std::string socket;
  std::string gains_file;
  std::string fault;
};

ExitCode send(const std::string& socket, const nlohmann::json& request) {
  std::string reply;
  try {
    reply = rt::control_request(socket, request.dump());
  } catch (const std::runtime_error& e) {
    std::cerr << "error: " << e.what() << " (is `hydrosteer run --socket " << socket
              << "` running?)\n";
    return ExitCode::kRunFailed;
  }
  nlohmann::json parsed;
  try {
    parsed = nlohmann::json::parse(reply);
  } catch (const nlohmann::json::parse_error&) {
    std::cerr << "error: unreadable reply: " << reply << "\n";
    return ExitCode::kRunFailed;
  }
  const bool ok = parsed.value("ok", false);
  if (parsed.size() <= 2 && parsed.contains("message")) {
    (ok ? std::cout : std::cerr) << (ok ? "" : "error: ") << parsed["message"].get<std::string>()
                                 << "\n";
  } else {
    std::cout << parsed.dump(2) << "\n";
  }
  return ok ? ExitCode::kOk : ExitCode::kRunFailed;
}
}  // namespace

void register_ctl(CLI::App& app) {
  auto options = std::make_shared<CtlOptions>();
  CLI::App* cmd = app.add_subcommand(
      "ctl", "Control a running `hydrosteer run --socket PATH`: set-gains, stats, clear-fault, "
             "trigger-fault, stop");
  cmd->add_option("--socket", options->socket, "The run's control socket")->required();
  cmd->require_subcommand(1);
  CLI::App* set_gains = cmd->add_subcommand(
      "set-gains",
      "Hand new gains to the running controller: a JSON file as `tune` writes it "
      "({\"controllers\": [...]}, the entry of the running type is used) or one controller "
      "object ({\"type\": \"pid\", ...}). Validated off the loop, applied at a tick boundary; "
      "refused gains leave the loop's gains unchanged.");
  set_gains->add_option("FILE", options->gains_file, "Gains JSON file")->required();
  set_gains->callback([options] {
    std::string text;
    try {  // the same checks as every input file (regular file, size cap, UTF-8 text)
      text = io::read_text_file(options->gains_file, "gains file", io::kMaxGainsFileBytes);
    } catch (const io::InputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      finish(ExitCode::kInvalidInput);
    }
    finish(send(options->socket, {{"command", "set-gains"},
                                  {"source", options->gains_file},
                                  {"text", text}}));
  });
  cmd->add_subcommand("stats", "Print the running loop's statistics (JSON)")->callback([options] {
    finish(send(options->socket, {{"command", "stats"}}));
  });
  cmd->add_subcommand("clear-fault", "Clear the supervisor's latched fault")->callback([options] {
    finish(send(options->socket, {{"command", "clear-fault"}}));
  });
  CLI::App* trigger = cmd->add_subcommand(
      "trigger-fault",
      "Inject now, for its duration_s, a fault the run was started with (--fault or [faults]; "
      "a start_s beyond the run's end makes it on-demand only)");
  trigger->add_option("NAME", options->fault, "The fault's name (cli_1, ... for --fault)")->required();
  trigger->callback([options] {
    finish(send(options->socket, {{"command", "trigger-fault"}, {"fault", options->fault}}));
  });
  cmd->add_subcommand("stop", "Stop the loop cleanly (valve safe, log finished)")->callback([options] {
    finish(send(options->socket, {{"command", "stop"}}));
  });
  cmd->footer(app::exit_code_help());
}

}  // namespace hydrosteer::cli
