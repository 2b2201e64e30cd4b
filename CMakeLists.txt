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

option(HYDROSTEER_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HYDROSTEER_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(HYDROSTEER_BUILD_APPS "Build the hydrosteer command line" ON)
option(HYDROSTEER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HYDROSTEER_TSAN "Build with ThreadSanitizer (the runtime's threads: make test-tsan)" OFF)
option(HYDROSTEER_FUZZ "Build the libFuzzer targets (clang; instruments everything, fuzz/)" OFF)

include(GNUInstallDirs)

# --- dependencies: all Debian packages, installed by scripts/install-deps.sh -------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_package(NLopt REQUIRED)
find_package(SUNDIALS 6 REQUIRED COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)

# --- warnings and sanitizers live in private interface targets (never exported) ----------------
add_library(hydrosteer_warnings INTERFACE)
target_compile_options(hydrosteer_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion)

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
  target_compile_options(hydrosteer_sanitizers INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(hydrosteer_sanitizers INTERFACE -fsanitize=address,undefined)
endif()

# --- the library --------------------------------------------------------------------------------
add_library(hydrosteer)
add_library(hydrosteer::hydrosteer ALIAS hydrosteer)
target_include_directories(hydrosteer PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hydrosteer
  PUBLIC Eigen3::Eigen fmt::fmt
  PRIVATE $<BUILD_INTERFACE:hydrosteer_warnings> $<BUILD_INTERFACE:hydrosteer_sanitizers>
          tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json PkgConfig::MATIO
          SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunlinsoldense_shared
          SUNDIALS::sunmatrixdense_shared TBB::tbb NLopt::nlopt)
set_target_properties(hydrosteer PROPERTIES POSITION_INDEPENDENT_CODE ON
                                            EXPORT_NAME hydrosteer)
# Each layer lists its own sources, so the folders show the architecture.
add_subdirectory(src/model)
add_subdirectory(src/control)
add_subdirectory(src/sim)
add_subdirectory(src/cvode)
add_subdirectory(src/analysis)
add_subdirectory(src/io)
add_subdirectory(src/rt)

if(HYDROSTEER_BUILD_APPS)
  add_subdirectory(apps/hydrosteer)
endif()

if(HYDROSTEER_FUZZ)
  add_subdirectory(fuzz)
endif()

if(HYDROSTEER_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(HYDROSTEER_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# --- install and export for find_package(hydrosteer) --------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS hydrosteer EXPORT hydrosteerTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/hydrosteer DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT hydrosteerTargets NAMESPACE hydrosteer::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hydrosteer)
configure_package_config_file(cmake/hydrosteerConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/hydrosteerConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hydrosteer)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/hydrosteerConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hydrosteerConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/hydrosteerConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hydrosteer)
