cmake_minimum_required(VERSION 3.25)
project(hydrosteer VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Electro-hydraulic servo position control toolkit")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# ccache, when installed, makes rebuilds across build trees (Release, ASan, worktrees) cheap.
find_program(HYDROSTEER_CCACHE ccache)
if(HYDROSTEER_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${HYDROSTEER_CCACHE})
endif()

# Tests, benchmarks and the CLI are built by default only when hydrosteer is the top-level
# project (not when a parent project pulls it in with add_subdirectory/FetchContent).
option(HYDROSTEER_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(HYDROSTEER_BUILD_BENCH "Build the Google Benchmark suite" ${PROJECT_IS_TOP_LEVEL})
option(HYDROSTEER_BUILD_APPS "Build the hydrosteer command line" ${PROJECT_IS_TOP_LEVEL})
option(HYDROSTEER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HYDROSTEER_TSAN "Build with ThreadSanitizer (the runtime's threads: make test-tsan)" OFF)
option(HYDROSTEER_FUZZ "Build the libFuzzer targets (clang; instruments everything, fuzz/)" OFF)
option(HYDROSTEER_WERROR "Treat compiler warnings as errors (on in CI, .ci/run)" OFF)
option(HYDROSTEER_UNITY_BUILD
       "Compile each library, the CLI and each test suite as a few unity files (faster cold builds)" ON)
# The Python module (apps/python, docs/python.md) is not built in the sanitizer trees: an
# extension instrumented with ASan/TSan cannot be loaded into Debian's uninstrumented
# /usr/bin/python3 (the sanitizer runtime must come first in the process, i.e. LD_PRELOAD), so
# its tests could not run there anyway.
if(PROJECT_IS_TOP_LEVEL AND NOT HYDROSTEER_SANITIZE AND NOT HYDROSTEER_TSAN AND NOT HYDROSTEER_FUZZ)
  set(_hydrosteer_python_default ON)
else()
  set(_hydrosteer_python_default OFF)
endif()
option(HYDROSTEER_BUILD_PYTHON "Build the Python module hydrosteer (pybind11)"
       ${_hydrosteer_python_default})

include(GNUInstallDirs)

# hydrosteer_unity_build(target batch_size): the target's sources compiled `batch_size` to a
# unity file when HYDROSTEER_UNITY_BUILD is on. For targets whose files share heavy header-only
# code (CLI11, GoogleTest): it is parsed and optimised once per batch instead of once per file.
function(hydrosteer_unity_build target batch_size)
  if(HYDROSTEER_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE BATCH
                          UNITY_BUILD_BATCH_SIZE ${batch_size})
  endif()
endfunction()

# --- dependencies: all Debian packages, installed by scripts/install-deps.sh -------------------
# Which component needs which is in docs/architecture.md ("Components"); a consumer that asks
# find_package(hydrosteer COMPONENTS control sim) is handed only Eigen and fmt.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)                        # model, control, sim
find_package(fmt REQUIRED)                                         # model, control, sim
find_package(SUNDIALS 6 REQUIRED COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense)  # cvode
find_package(TBB REQUIRED)                                         # analysis
find_package(NLopt REQUIRED)                                       # analysis
find_package(nlohmann_json 3.10 REQUIRED)                          # analysis, io (header-only)
find_package(tomlplusplus REQUIRED)                                # io, campaign
find_package(SQLite3 REQUIRED)                                     # campaign (the database)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)            # io's plug-in (dlopen'ed)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)            # analysis (private: the FFT)
if(HYDROSTEER_BUILD_APPS)
  find_package(CLI11 REQUIRED)                                     # apps
endif()

# --- warnings and sanitizers live in private interface targets (never exported) ----------------
add_library(hydrosteer_warnings INTERFACE)
target_compile_options(hydrosteer_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion)
if(HYDROSTEER_WERROR)
  target_compile_options(hydrosteer_warnings INTERFACE -Werror)
endif()

add_library(hydrosteer_sanitizers INTERFACE)
if(HYDROSTEER_SANITIZE)
  target_compile_options(hydrosteer_sanitizers INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(hydrosteer_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
if(HYDROSTEER_TSAN)
  target_compile_options(hydrosteer_sanitizers INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(hydrosteer_sanitizers INTERFACE -fsanitize=thread)
endif()
if(HYDROSTEER_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HYDROSTEER_FUZZ needs clang (libFuzzer): CXX=clang++-14")
  endif()
  # Coverage feedback and sanitizers in the library too; the targets link -fsanitize=fuzzer.
  # Coverage leaves out the components and the hot numerical code no fuzz input reaches
  # (fuzz/coverage_ignorelist.txt.in says why). Neither ninja nor ccache sees the list's
  # contents: after editing it, rebuild the tree from scratch.
  configure_file(fuzz/coverage_ignorelist.txt.in
                 ${PROJECT_BINARY_DIR}/fuzz/coverage_ignorelist.txt @ONLY)
  target_compile_options(hydrosteer_sanitizers INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined
    -fsanitize-coverage-ignorelist=${PROJECT_BINARY_DIR}/fuzz/coverage_ignorelist.txt)
  target_link_options(hydrosteer_sanitizers INTERFACE -fsanitize=address,undefined)
endif()

# --- the library: one exported component per layer ---------------------------------------------
# Layer order (docs/architecture.md): model < control < sim < {cvode, rt < {hil, comedi}}
# < analysis < io < campaign < app < apps (analysis uses cvode, io uses rt).
# Each layer is a static library hydrosteer_<layer>, exported as hydrosteer::<layer>, that links
# the layer below PUBLIC and its own third-party libraries PRIVATE; tests/layering checks that no
# header or source includes a layer above its own.
include(CMakePackageConfigHelpers)
set(HYDROSTEER_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/hydrosteer)

function(hydrosteer_add_component name)
  set(target hydrosteer_${name})
  add_library(${target} ${ARGN})
  add_library(hydrosteer::${name} ALIAS ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target}
    PRIVATE $<BUILD_INTERFACE:hydrosteer_warnings> $<BUILD_INTERFACE:hydrosteer_sanitizers>)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${name})
  # Four of a component's files to a unity file: they share toml++, nlohmann-json, Eigen and
  # fmt, parsed once per batch (bench/README.md, "Build"). So a component's file-local names
  # must differ between its files.
  hydrosteer_unity_build(${target} 4)
  install(TARGETS ${target} EXPORT hydrosteer_${name}Targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT hydrosteer_${name}Targets NAMESPACE hydrosteer::
          DESTINATION ${HYDROSTEER_CMAKE_DIR})
endfunction()

add_subdirectory(src/model)     # hydrosteer::model     Eigen, fmt
add_subdirectory(src/control)   # hydrosteer::control   + model
add_subdirectory(src/sim)       # hydrosteer::sim       + control
add_subdirectory(src/cvode)     # hydrosteer::cvode     + sim, SUNDIALS
add_subdirectory(src/rt)        # hydrosteer::rt        + sim, threads (the real-time runtime)
                                # hydrosteer::hil       + rt, libsodium (HIL link, plant server)
                                # hydrosteer::comedi    + rt, comedilib (DAQ backend)
                                # hydrosteer::panel     + rt, civetweb (browser panel)
add_subdirectory(src/analysis)  # hydrosteer::analysis  + sim, cvode, TBB, NLopt
add_subdirectory(src/identify)  # hydrosteer::identify  + analysis, Ceres, FFTW (system
                                # identification on in-memory logs)
add_subdirectory(src/io)        # hydrosteer::io        + analysis, rt, toml++, nlohmann-json;
                                # the .mat plug-in libhydrosteer_matio.so links matio
add_subdirectory(src/campaign)  # hydrosteer::campaign  + io, SQLite, toml++; the MPI plug-in
                                # libhydrosteer_mpi.so links MPI
add_subdirectory(src/app)       # hydrosteer::app       + campaign, hil, comedi (the pipelines)

# hydrosteer::hydrosteer: everything (what the CLI, the tests and the benchmarks link).
add_library(hydrosteer INTERFACE)
add_library(hydrosteer::hydrosteer ALIAS hydrosteer)
target_link_libraries(hydrosteer INTERFACE hydrosteer_model hydrosteer_control hydrosteer_sim
                                           hydrosteer_cvode hydrosteer_rt hydrosteer_hil
                                           hydrosteer_comedi hydrosteer_panel hydrosteer_analysis
                                           hydrosteer_identify hydrosteer_io hydrosteer_campaign
                                           hydrosteer_app)
set_target_properties(hydrosteer PROPERTIES EXPORT_NAME hydrosteer)

# --- the API reference from the headers (Doxygen, Debian's doxygen; no Graphviz) ----------------
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(HYDROSTEER_DOCS_DIR ${PROJECT_BINARY_DIR}/docs/api)
  configure_file(docs/Doxyfile.in ${PROJECT_BINARY_DIR}/docs/Doxyfile @ONLY)
  add_custom_target(docs
    COMMAND ${CMAKE_COMMAND} -E make_directory ${HYDROSTEER_DOCS_DIR}
    COMMAND Doxygen::doxygen ${PROJECT_BINARY_DIR}/docs/Doxyfile
    COMMENT "API reference: ${HYDROSTEER_DOCS_DIR}/html/index.html"
    VERBATIM)
endif()

if(HYDROSTEER_BUILD_APPS)
  add_subdirectory(apps/hydrosteer)
endif()
if(HYDROSTEER_BUILD_PYTHON)
  add_subdirectory(apps/python)
endif()

if(HYDROSTEER_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# After enable_testing(): fuzz/ adds a test of what its targets link (with the tests enabled).
if(HYDROSTEER_FUZZ)
  add_subdirectory(fuzz)
endif()

if(HYDROSTEER_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# hydrosteer_installables: every target an install(TARGETS) rule installs (the components that
# hydrosteer::hydrosteer links, the .mat and MPI plug-ins, the CLI, the Python module), and
# nothing else: what `make install` and `make reproduce` build (not the tests and benchmarks).
get_target_property(_hydrosteer_components hydrosteer INTERFACE_LINK_LIBRARIES)
add_custom_target(hydrosteer_installables)
foreach(_target IN LISTS _hydrosteer_components ITEMS hydrosteer_matio hydrosteer_mpi
                hydrosteer_cli hydrosteer_python)
  if(TARGET ${_target})
    add_dependencies(hydrosteer_installables ${_target})
  endif()
endforeach()

# --- install and export for find_package(hydrosteer [COMPONENTS ...]) ---------------------------
install(TARGETS hydrosteer EXPORT hydrosteerTargets)
install(DIRECTORY include/hydrosteer DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT hydrosteerTargets NAMESPACE hydrosteer:: DESTINATION ${HYDROSTEER_CMAKE_DIR})
configure_package_config_file(cmake/hydrosteerConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/hydrosteerConfig.cmake
  INSTALL_DESTINATION ${HYDROSTEER_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/hydrosteerConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hydrosteerConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/hydrosteerConfigVersion.cmake
        DESTINATION ${HYDROSTEER_CMAKE_DIR})
