# hydrosteer::io: formats and files only: TOML configuration (scenarios, the runtime's tables,
# the comedi rig), CSV input, gains JSON, trace/summary/series output through atomic file
# sets, input classification (the only layer that reads or writes files; no pipeline: those
# are hydrosteer::app's). Adds toml++ and nlohmann-json (private). matio is not linked: the
# .mat writer loads the plug-in libhydrosteer_matio.so (below) on first use (mat_plugin_abi.h,
# docs/architecture.md).
hydrosteer_add_component(io
  error.cpp input_file.cpp load_context.cpp config.cpp csv_reader.cpp atomic_file.cpp
  csv_writer.cpp mat_writer.cpp mat_file.cpp frequency_response_writers.cpp summary.cpp run_outputs.cpp
  scenario_toml.cpp gains_file.cpp parameter_docs.cpp comedi_rig.cpp
  runtime_config.cpp series_csv.cpp plugin_loader.cpp identify_table.cpp
  experiment_log.cpp)
target_link_libraries(hydrosteer_io PUBLIC hydrosteer_analysis hydrosteer_rt ${CMAKE_DL_LIBS}
  PRIVATE tomlplusplus::tomlplusplus $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)

# The matio plug-in: a MODULE (dlopen'ed, never linked) with a C interface, the only code that
# calls matio. Installed in <prefix>/<libdir>/hydrosteer/; in the build tree it sits at the same
# place relative to bin/, so "<executable's dir>/<relative dir>" finds it in both.
set(HYDROSTEER_MAT_PLUGIN_DIR ${CMAKE_INSTALL_LIBDIR}/hydrosteer)
file(RELATIVE_PATH plugin_relative_dir ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/hydrosteer)
set(plugin_build_dir ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/${plugin_relative_dir})
cmake_path(NORMAL_PATH plugin_build_dir)
add_library(hydrosteer_matio MODULE matio_plugin.cpp)
target_link_libraries(hydrosteer_matio PRIVATE PkgConfig::MATIO hydrosteer_warnings
                                               hydrosteer_sanitizers)
set_target_properties(hydrosteer_matio PROPERTIES
  OUTPUT_NAME hydrosteer_matio CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${plugin_build_dir})
install(TARGETS hydrosteer_matio LIBRARY DESTINATION ${HYDROSTEER_MAT_PLUGIN_DIR})
set_source_files_properties(mat_file.cpp PROPERTIES COMPILE_DEFINITIONS
  "HYDROSTEER_MAT_PLUGIN_FILE=\"$<TARGET_FILE_NAME:hydrosteer_matio>\";HYDROSTEER_MAT_PLUGIN_RELATIVE_DIR=\"${plugin_relative_dir}\";HYDROSTEER_MAT_PLUGIN_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_LIBDIR}/hydrosteer\";HYDROSTEER_MAT_PLUGIN_BUILD_DIR=\"${plugin_build_dir}\"")
# A program linking the installed hydrosteer::io finds the plug-in of that install through its
# RUNPATH (relocatable: the exported target names it relative to the install prefix).
target_link_options(hydrosteer_io INTERFACE
  "$<INSTALL_INTERFACE:LINKER:-rpath,$<INSTALL_PREFIX>/${HYDROSTEER_MAT_PLUGIN_DIR}>")
# Whoever links io writes .mat files only if the plug-in is built: build it with io.
add_dependencies(hydrosteer_io hydrosteer_matio)

# Where the plug-ins are (this one and hydrosteer::campaign's MPI transport), for the other
# components' lists.
set(HYDROSTEER_PLUGIN_RELATIVE_DIR ${plugin_relative_dir} PARENT_SCOPE)
set(HYDROSTEER_PLUGIN_BUILD_DIR ${plugin_build_dir} PARENT_SCOPE)
set(HYDROSTEER_PLUGIN_INSTALL_SUBDIR ${HYDROSTEER_MAT_PLUGIN_DIR} PARENT_SCOPE)
