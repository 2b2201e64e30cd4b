# hydrosteer::io: TOML configuration, CSV input, gains JSON, trace/summary output (the only
# layer that touches files), and the runtime's configuration (rt's config types). Adds toml++,
# nlohmann-json and matio (private).
hydrosteer_add_component(io
  error.cpp input_file.cpp load_context.cpp config.cpp csv_reader.cpp atomic_file.cpp
  csv_writer.cpp mat_writer.cpp summary.cpp run_outputs.cpp scenario_runner.cpp scenario_toml.cpp
  gains_file.cpp parameter_docs.cpp simulate.cpp comedi_rig.cpp runtime_config.cpp run_budget.cpp
  preflight.cpp)
target_link_libraries(hydrosteer_io PUBLIC hydrosteer_analysis hydrosteer_rt
  PRIVATE tomlplusplus::tomlplusplus $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
          PkgConfig::MATIO)
