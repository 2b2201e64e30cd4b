# The pipelines of hydrosteer::app as library functions: simulate (its outputs, refusals and
# exit codes) and the one run path every pipeline shares.
hydrosteer_add_test_suite(app_tests simulate_test.cpp one_run_path_test.cpp tune_test.cpp
                          health_test.cpp check_gains_test.cpp)
target_include_directories(app_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/io)  # io_test_support
target_compile_definitions(app_tests PRIVATE
  HYDROSTEER_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")
