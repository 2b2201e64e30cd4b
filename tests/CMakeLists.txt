include(GoogleTest)
# Shared test support (allocation counter, helpers): needs no hydrosteer component itself.
add_library(hydrosteer_test_support STATIC support/allocation_counter.cpp)
target_include_directories(hydrosteer_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hydrosteer_test_support PUBLIC GTest::gtest PRIVATE hydrosteer_sanitizers)

# One test executable per library layer: tests/<layer>/*_test.cpp listed in its CMakeLists.
#   hydrosteer_add_test_suite(name sources... [COMPONENTS hydrosteer::rt ...])
# links the given components (default: hydrosteer::hydrosteer, everything). A suite that names
# only the components it tests builds (e.g. under ThreadSanitizer, make test-tsan) and links
# only those.
function(hydrosteer_add_test_suite name)
  cmake_parse_arguments(PARSE_ARGV 1 suite "" "" "COMPONENTS")
  if(NOT suite_COMPONENTS)
    set(suite_COMPONENTS hydrosteer::hydrosteer)
  endif()
  add_executable(${name} ${suite_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${suite_COMPONENTS} hydrosteer_test_support
                        GTest::gtest_main hydrosteer_warnings hydrosteer_sanitizers)
  # GoogleTest and the standard headers every test file includes, parsed once per suite instead
  # of once per file (the suites are most of the files a build compiles).
  target_precompile_headers(${name} PRIVATE <gtest/gtest.h> <Eigen/Core> <algorithm> <cmath>
                            <string> <vector>)
  # And a few test files to a unity file: GoogleTest's and the library's templates are
  # instantiated and optimised once per batch instead of once per file (bench/README.md,
  # "Build"). The files of a suite keep their helpers in anonymous namespaces with distinct
  # names; HYDROSTEER_UNITY_BUILD=OFF compiles file by file.
  hydrosteer_unity_build(${name} 4)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "HYDROSTEER_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

# Properties of tests that gtest_discover_tests adds only when ctest runs: appended to an
# include file of this directory that ctest reads after the discovered tests (ctest ignores a
# name that is no test). hydrosteer_discovered_test_properties(TEST PROPERTY VALUE ...).
#
# One use: `ctest -j` starts the tests of highest COST first. A fresh clone (CI) has no timing
# history (Testing/Temporary/CTestCostData.txt), so without a COST the longest tests start where
# they are declared: in CI's ASan+UBSan pass the last of them (identify on rig A, 607 s) ran
# alone at the end while the other core idled. The COSTs given are seconds measured under
# ASan+UBSan; only their order counts.
function(hydrosteer_discovered_test_properties test)
  set(file ${CMAKE_CURRENT_BINARY_DIR}/discovered_test_properties.cmake)
  get_property(included DIRECTORY PROPERTY TEST_INCLUDE_FILES)
  if(NOT file IN_LIST included)
    file(WRITE ${file} "")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${file})
  endif()
  list(JOIN ARGN " " properties)
  file(APPEND ${file} "set_tests_properties(${test} PROPERTIES ${properties})\n")
endfunction()

# Rig A identified once for the suite: RigA.IdentifiedOnTrainReproducesValidWithinTheNoiseCaps
# (tests/identify) fits the train log and leaves the model here, the fixture rig_a_identified;
# freqresp.cli_rig_identified (tests/freqresp) compares it with the log's frequency response.
set(HYDROSTEER_RIG_A_IDENTIFIED_DIR ${CMAKE_CURRENT_BINARY_DIR}/identify/rig_a_identified)

add_subdirectory(model)
add_subdirectory(control)
add_subdirectory(sim)
add_subdirectory(io)
add_subdirectory(analysis)
add_subdirectory(identify)  # system identification: rig A, the own plant, bad logs
add_subdirectory(campaign)  # campaigns: sampling, file, store, runner, engines, kill -9, ranks
add_subdirectory(app)       # the pipelines (simulate's run path)
add_subdirectory(bit_identity)  # shipped scenarios and reproduce --quick: the golden bytes
add_subdirectory(rt)
add_subdirectory(plot)  # `hydrosteer plot` and `compare` through the binary
add_subdirectory(octave)  # Octave reads the exported models and trace.mat (margin, bode)
add_subdirectory(freqresp)  # `hydrosteer freqresp` through the binary
add_subdirectory(campaign_report)  # `hydrosteer campaign report` on synthetic databases
add_subdirectory(layering)  # include order of the layers, and the install/consumer test
add_subdirectory(format)    # the C++ formatting check (scripts/check_format.sh) and its self-test
add_subdirectory(install)   # the installed CLI (and Python module) run from a scratch prefix
if(HYDROSTEER_BUILD_PYTHON AND HYDROSTEER_BUILD_APPS)
  add_subdirectory(python)  # the Python module, against the CLI's outputs
endif()

# `make docs` stays warning-free (Doxyfile: WARN_AS_ERROR = FAIL_ON_WARNINGS); not in the
# sanitizer trees, where it would only repeat the same check.
if(TARGET docs AND NOT HYDROSTEER_SANITIZE AND NOT HYDROSTEER_FUZZ AND NOT HYDROSTEER_TSAN)
  add_test(NAME docs.api_reference_has_no_warnings
           COMMAND Doxygen::doxygen ${PROJECT_BINARY_DIR}/docs/Doxyfile)
endif()
