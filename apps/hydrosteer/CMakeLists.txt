# The hydrosteer CLI: main.cpp wires the subcommands, one cmd_*.cpp per subcommand.
add_executable(hydrosteer_cli main.cpp cmd_simulate.cpp cmd_check.cpp cmd_params.cpp
               cmd_tune.cpp cmd_reproduce.cpp cmd_check_gains.cpp
               cmd_keygen.cpp cmd_plant_server.cpp cmd_run.cpp cmd_ctl.cpp
               cmd_plot.cpp script_options.cpp scenario_options.cpp
               cmd_campaign.cpp cmd_campaign_replay.cpp cmd_campaign_report.cpp cmd_freqresp.cpp
               cmd_identify.cpp cmd_excite.cpp)
set_target_properties(hydrosteer_cli PROPERTIES OUTPUT_NAME hydrosteer)
# One executable for every subcommand, so it links every component (hydrosteer::hydrosteer:
# the offline layers and the runtime with its HIL link and DAQ backend).
target_link_libraries(hydrosteer_cli PRIVATE hydrosteer::hydrosteer CLI11::CLI11
                      hydrosteer_warnings hydrosteer_sanitizers)
# CLI11 is header-only and every cmd_*.cpp includes it: parse it once for the whole executable.
target_precompile_headers(hydrosteer_cli PRIVATE <CLI/CLI.hpp> <fmt/format.h> <string> <vector>)
# Debian's CLI11 (2.1) has no compiled mode (CLI11_COMPILE): every file that registers options
# instantiates and optimises CLI::App's inline code again. Two unity files (one per core) compile
# it twice instead of 17 times (bench/README.md, "Build"); HYDROSTEER_UNITY_BUILD=OFF compiles
# file by file.
hydrosteer_unity_build(hydrosteer_cli 9)
install(TARGETS hydrosteer_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
