# hydrosteer::app: the application pipelines, one library function each with a request and a
# result struct and no printing (docs/architecture.md, "Pipelines"): what the CLI's commands and
# the Python module both call. It links every component below it (the real-time session's
# backends included), so it adds no third-party library of its own.
hydrosteer_add_component(app
  exit_code.cpp scenario_source.cpp scenario_runner.cpp preflight.cpp python_script.cpp
  simulate.cpp check.cpp check_gains.cpp tune.cpp reproduce.cpp campaign.cpp run.cpp
  plant_server.cpp freqresp.cpp uncertainty.cpp identify.cpp)
target_link_libraries(hydrosteer_app PUBLIC hydrosteer_campaign hydrosteer_io hydrosteer_identify
                                            hydrosteer_analysis
                                            hydrosteer_rt hydrosteer_hil hydrosteer_comedi
                                            hydrosteer_panel
                      PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)

# The Python scripts the pipelines run (python/*.py, e.g. reproduce's make_report.py) sit at one
# path relative to the executable in both trees (app/python_script.hpp): installed, every
# python/*.py goes to <prefix>/share/hydrosteer/python; the build tree mirrors that layout with
# a symlink <build>/share/hydrosteer/python -> <source>/python, so a script added or edited in
# python/ is picked up without a rebuild, and the installed CLI never looks into the source tree.
set(HYDROSTEER_SCRIPT_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/hydrosteer/python)
file(RELATIVE_PATH _script_dir_from_bin ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/hydrosteer/python)
set_source_files_properties(python_script.cpp PROPERTIES
  COMPILE_DEFINITIONS "HYDROSTEER_SCRIPT_DIR_FROM_BIN=\"${_script_dir_from_bin}\"")
cmake_path(APPEND CMAKE_RUNTIME_OUTPUT_DIRECTORY ${_script_dir_from_bin}
           OUTPUT_VARIABLE _build_script_dir)
cmake_path(NORMAL_PATH _build_script_dir)
cmake_path(GET _build_script_dir PARENT_PATH _build_script_parent)
file(MAKE_DIRECTORY ${_build_script_parent})
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/python ${_build_script_dir} SYMBOLIC)
# The shipped scenarios and campaign files beside the scripts, the same way: reproduce reads the
# uncertainty set U from <share>/hydrosteer/scenarios/campaigns/realistic_uncertainty.toml.
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/scenarios ${_build_script_parent}/scenarios SYMBOLIC)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/hydrosteer/scenarios
        FILES_MATCHING PATTERN "*.toml" PATTERN "*.csv")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/python/ DESTINATION ${HYDROSTEER_SCRIPT_INSTALL_DIR}
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
# For the Python module, which is not an executable of <prefix>/bin: the scripts' directory
# (build tree and installed), handed to the pipelines' requests (apps/python).
set(HYDROSTEER_BUILD_SCRIPT_DIR ${_build_script_dir} PARENT_SCOPE)
set(HYDROSTEER_SCRIPT_INSTALL_DIR ${HYDROSTEER_SCRIPT_INSTALL_DIR} PARENT_SCOPE)
