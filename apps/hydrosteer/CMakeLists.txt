# The hydrosteer CLI: main.cpp wires the subcommands, one cmd_*.cpp per subcommand.
add_executable(hydrosteer_cli main.cpp cmd_simulate.cpp cmd_check.cpp cmd_params.cpp
               cmd_tune.cpp cmd_reproduce.cpp cmd_check_gains.cpp
               cmd_keygen.cpp cmd_plant_server.cpp cmd_run.cpp cmd_ctl.cpp realtime_run.cpp
               script_path.cpp cmd_plot.cpp python_script.cpp scenario_options.cpp
               cmd_campaign.cpp cmd_campaign_report.cpp cmd_identify.cpp cmd_excite.cpp)
set_target_properties(hydrosteer_cli PROPERTIES OUTPUT_NAME hydrosteer)
# One executable for every subcommand, so it links every component (hydrosteer::hydrosteer:
# the offline layers and the runtime with its HIL link and DAQ backend).
target_link_libraries(hydrosteer_cli PRIVATE hydrosteer::hydrosteer CLI11::CLI11
                      hydrosteer_warnings hydrosteer_sanitizers)
# CLI11 is header-only and every cmd_*.cpp includes it: parse it once for the whole executable.
target_precompile_headers(hydrosteer_cli PRIVATE <CLI/CLI.hpp> <fmt/format.h> <string> <vector>)
install(TARGETS hydrosteer_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The Python scripts subcommands run (python/*.py, e.g. reproduce's make_report.py) sit at one
# path relative to the executable in both trees (script_path.hpp): installed, every python/*.py
# goes to <prefix>/share/hydrosteer/python; the build tree mirrors that layout with a symlink
# <build>/share/hydrosteer/python -> <source>/python, so a script added or edited in python/ is
# picked up without a rebuild, and the installed CLI never looks into the source tree.
set(HYDROSTEER_SCRIPT_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/hydrosteer/python)
file(RELATIVE_PATH _script_dir_from_bin ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/hydrosteer/python)
set_source_files_properties(script_path.cpp PROPERTIES
  COMPILE_DEFINITIONS "HYDROSTEER_SCRIPT_DIR_FROM_BIN=\"${_script_dir_from_bin}\"")
cmake_path(APPEND CMAKE_RUNTIME_OUTPUT_DIRECTORY ${_script_dir_from_bin}
           OUTPUT_VARIABLE _build_script_dir)
cmake_path(NORMAL_PATH _build_script_dir)
cmake_path(GET _build_script_dir PARENT_PATH _build_script_parent)
file(MAKE_DIRECTORY ${_build_script_parent})
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/python ${_build_script_dir} SYMBOLIC)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/python/ DESTINATION ${HYDROSTEER_SCRIPT_INSTALL_DIR}
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
