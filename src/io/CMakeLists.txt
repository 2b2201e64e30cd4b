# io layer: TOML configuration, CSV input, trace/summary output (the only layer that touches files).
target_sources(hydrosteer PRIVATE
  error.cpp input_file.cpp load_context.cpp config.cpp csv_reader.cpp atomic_file.cpp csv_writer.cpp
  mat_writer.cpp summary.cpp run_outputs.cpp scenario_runner.cpp scenario_toml.cpp
  parameter_docs.cpp simulate.cpp comedi_rig.cpp runtime_config.cpp run_budget.cpp
  preflight.cpp)
