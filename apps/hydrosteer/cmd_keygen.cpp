// `hydrosteer keygen`: write a pre-shared key for the HIL link (mode 0600, atomic).
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "hydrosteer/rt/key_file.hpp"

namespace hydrosteer::cli {

void register_keygen(CLI::App& app) {
  struct Options {
    std::string out;
    bool force = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "keygen",
      "Write a fresh 256-bit pre-shared key for the HIL link (plant-server and run --backend "
      "hil) to FILE, mode 0600. An existing FILE is kept unless --force is given.");
  cmd->add_option("--out", options->out, "Key file to write")->required();
  cmd->add_flag("--force", options->force, "Replace an existing key file");
  cmd->footer(app::exit_code_help());
  cmd->callback([options] {
    try {
      rt::write_key_file(options->out, rt::generate_key(),
                         options->force ? rt::KeyOverwrite::kReplace : rt::KeyOverwrite::kRefuse);
    } catch (const rt::KeyFileError& e) {
      std::cerr << "error: " << e.what() << "\n";
      finish(ExitCode::kInvalidInput);
    }
    std::cout << fmt::format("wrote      {} (mode 0600; copy it to the other side of the link "
                             "over a trusted channel)\n",
                             options->out);
  });
}

}  // namespace hydrosteer::cli
