# analysis tests are listed here as they land
hydrosteer_add_test_suite(analysis_tests batch_test.cpp metrics_test.cpp experiment_test.cpp tuning_test.cpp
                          paper_scenario_files_test.cpp reproduction_test.cpp)

# `hydrosteer reproduce --quick` end to end in a scratch directory: data, figures and report,
# and the report's path as the last line of stdout (what `make reproduce` relies on).
if(HYDROSTEER_BUILD_APPS)
  set(_reproduce_dir ${CMAKE_CURRENT_BINARY_DIR}/reproduce_quick)
  add_test(NAME reproduce_quick_end_to_end
           COMMAND sh -c "rm -rf '${_reproduce_dir}' && last=$('$<TARGET_FILE:hydrosteer_cli>' reproduce --quick --quiet --threads 2 --out '${_reproduce_dir}' | tail -n 1) && test \"$last\" = '${_reproduce_dir}/report.md' && test -s '${_reproduce_dir}/report.md' && test -s '${_reproduce_dir}/metrics.json' && test -s '${_reproduce_dir}/figures/fig6_tracking_errors_no_disturbance.png' && test -s '${_reproduce_dir}/figures/fig9_tracking_errors_external_disturbance.svg' && test -s '${_reproduce_dir}/traces/paper_4_2_1_no_disturbance__absmc_do__tuned.csv' && test -s '${_reproduce_dir}/traces/paper_4_2_1_no_disturbance__absmc_do__tuned.mat' && test -s '${_reproduce_dir}/gains_tuned.json'")
endif()
