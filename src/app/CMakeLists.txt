# hydrosteer::app: the application pipelines, one library function each with a request and a
# result struct and no printing (docs/architecture.md, "Pipelines"): what the CLI's commands and
# the Python module both call.
hydrosteer_add_component(app exit_code.cpp scenario_runner.cpp preflight.cpp simulate.cpp identify.cpp)
target_link_libraries(hydrosteer_app PUBLIC hydrosteer_campaign hydrosteer_io hydrosteer_identify
                                            hydrosteer_analysis
                                            hydrosteer_rt hydrosteer_hil hydrosteer_comedi)
target_link_libraries(hydrosteer_app PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
