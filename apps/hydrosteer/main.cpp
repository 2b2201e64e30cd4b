// Placeholder entry point while the io layer lands; replaced by the subcommand wiring.
#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
  CLI::App app{"hydrosteer: electro-hydraulic servo position control toolkit"};
  app.require_subcommand(0, 1);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
