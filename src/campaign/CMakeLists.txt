# hydrosteer::campaign: campaigns of many runs (docs/campaigns.md): the campaign file
# (config.cpp), sampling plans, distributions and the stored metric columns (sampling.cpp), the
# runner that turns a run index into a run and its record (runner.cpp), the threaded engine
# (engine.cpp), the MPI engine (mpi.cpp, through the plug-in below) and the SQLite store
# (store.cpp). Adds SQLite and toml++ (private).
# The campaign file is read with io's TOML table loader (src/io/table_loader.hpp and the
# headers it includes, private to the build: toml++ is not part of any installed header), and
# the MPI plug-in is found by io's plug-in loader (src/io/plugin_loader.hpp), so this component
# sees src/io's private headers; the symbols are io's (hydrosteer::io, linked PUBLIC).
hydrosteer_add_component(campaign sampling.cpp config.cpp runner.cpp engine.cpp mpi.cpp store.cpp)
# store.cpp's Impl holds RAII types of its anonymous namespace (the SQLite handles); in a unity
# file GCC's -Wsubobject-linkage takes that for a header's type, so it compiles on its own.
set_source_files_properties(store.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_include_directories(hydrosteer_campaign PRIVATE ${PROJECT_SOURCE_DIR}/src/io)
target_link_libraries(hydrosteer_campaign PUBLIC hydrosteer_io hydrosteer_analysis ${CMAKE_DL_LIBS}
  PRIVATE tomlplusplus::tomlplusplus $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
          SQLite::SQLite3)

# The MPI plug-in (mpi_plugin_abi.h): the campaign engine's transport, the only code that calls
# MPI, loaded by mpi.cpp when a campaign runs under mpirun. Built when CMake finds MPI
# (Debian's Open MPI, scripts/install-deps.sh); without it an MPI campaign is refused with a
# message, and every other command is unaffected. It sits next to io's matio plug-in
# (HYDROSTEER_PLUGIN_* from src/io/CMakeLists.txt).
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
    LIBRARY_OUTPUT_DIRECTORY ${HYDROSTEER_PLUGIN_BUILD_DIR})
  install(TARGETS hydrosteer_mpi LIBRARY DESTINATION ${HYDROSTEER_PLUGIN_INSTALL_SUBDIR})
  add_dependencies(hydrosteer_campaign hydrosteer_mpi)
endif()
set(HYDROSTEER_HAVE_MPI ${MPI_CXX_FOUND} PARENT_SCOPE)
set_source_files_properties(mpi.cpp PROPERTIES COMPILE_DEFINITIONS
  "HYDROSTEER_MPI_PLUGIN_FILE=\"${HYDROSTEER_MPI_PLUGIN_FILE}\";HYDROSTEER_PLUGIN_RELATIVE_DIR=\"${HYDROSTEER_PLUGIN_RELATIVE_DIR}\";HYDROSTEER_PLUGIN_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_LIBDIR}/hydrosteer\";HYDROSTEER_PLUGIN_BUILD_DIR=\"${HYDROSTEER_PLUGIN_BUILD_DIR}\"")
