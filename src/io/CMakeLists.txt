# hydrosteer::io: TOML configuration, CSV input, gains JSON, trace/summary output (the only
# layer that touches files), the runtime's configuration (rt's config types) and the campaign
# database. Adds toml++, nlohmann-json and SQLite (all private). matio is not linked: the .mat
# writer loads the plug-in libhydrosteer_matio.so (below) on first use (mat_plugin_abi.h,
# docs/architecture.md).
hydrosteer_add_component(io
  error.cpp input_file.cpp load_context.cpp config.cpp csv_reader.cpp atomic_file.cpp
  csv_writer.cpp mat_writer.cpp mat_file.cpp frequency_response_writers.cpp summary.cpp run_outputs.cpp scenario_runner.cpp
  scenario_toml.cpp gains_file.cpp parameter_docs.cpp simulate.cpp comedi_rig.cpp
  runtime_config.cpp run_budget.cpp preflight.cpp
  campaign_config.cpp campaign_store.cpp campaign_runner.cpp campaign_engine.cpp  # campaigns
  campaign_mpi.cpp plugin_loader.cpp)
target_link_libraries(hydrosteer_io PUBLIC hydrosteer_analysis hydrosteer_rt ${CMAKE_DL_LIBS}
  PRIVATE tomlplusplus::tomlplusplus $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
          SQLite::SQLite3)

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

# The MPI plug-in (mpi_plugin_abi.h): the campaign engine's transport, the only code that calls
# MPI, loaded by campaign_mpi.cpp when a campaign runs under mpirun. Built when CMake finds MPI
# (Debian's Open MPI, scripts/install-deps.sh); without it an MPI campaign is refused with a
# message, and every other command is unaffected.
# The C API through the CXX component (the project enables no C compiler); MPI's deprecated C++
# bindings (libmpi_cxx) are not needed and not linked.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX QUIET)
set(HYDROSTEER_MPI_PLUGIN_FILE ${CMAKE_SHARED_MODULE_PREFIX}hydrosteer_mpi${CMAKE_SHARED_MODULE_SUFFIX})
if(MPI_CXX_FOUND)
  add_library(hydrosteer_mpi MODULE mpi_plugin.cpp)
  target_link_libraries(hydrosteer_mpi PRIVATE MPI::MPI_CXX hydrosteer_warnings hydrosteer_sanitizers)
  set_target_properties(hydrosteer_mpi PROPERTIES
    OUTPUT_NAME hydrosteer_mpi CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY ${plugin_build_dir})
  install(TARGETS hydrosteer_mpi LIBRARY DESTINATION ${HYDROSTEER_MAT_PLUGIN_DIR})
  add_dependencies(hydrosteer_io hydrosteer_mpi)
endif()
set(HYDROSTEER_HAVE_MPI ${MPI_CXX_FOUND} PARENT_SCOPE)
set_source_files_properties(campaign_mpi.cpp PROPERTIES COMPILE_DEFINITIONS
  "HYDROSTEER_MPI_PLUGIN_FILE=\"${HYDROSTEER_MPI_PLUGIN_FILE}\";HYDROSTEER_PLUGIN_RELATIVE_DIR=\"${plugin_relative_dir}\";HYDROSTEER_PLUGIN_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_LIBDIR}/hydrosteer\";HYDROSTEER_PLUGIN_BUILD_DIR=\"${plugin_build_dir}\"")
