# analysis tests are listed here as they land
hydrosteer_add_test_suite(analysis_tests batch_test.cpp metrics_test.cpp experiment_test.cpp tuning_test.cpp
                          assembly_reuse_test.cpp interleaved_test.cpp
                          paper_scenario_files_test.cpp reproduction_test.cpp
                          sampled_loop_test.cpp gain_certificate_test.cpp abc_settling_test.cpp
                          step_response_test.cpp frequency_response_test.cpp
                          spectral_estimate_test.cpp linearised_loop_test.cpp
                          uncertainty_comparison_test.cpp)

# `hydrosteer reproduce --quick` end to end in a scratch directory: data, figures and report,
# and the report's path as the last line of stdout (what `make reproduce` relies on).
if(HYDROSTEER_BUILD_APPS)
  set(_reproduce_dir ${CMAKE_CURRENT_BINARY_DIR}/reproduce_quick)
  add_test(NAME reproduce_quick_end_to_end
           COMMAND sh -c "rm -rf '${_reproduce_dir}' && last=$('$<TARGET_FILE:hydrosteer_cli>' reproduce --quick --quiet --threads 2 --out '${_reproduce_dir}' | tail -n 1) && test \"$last\" = '${_reproduce_dir}/report.md' && test -s '${_reproduce_dir}/report.md' && test -s '${_reproduce_dir}/metrics.json' && test -s '${_reproduce_dir}/figures/fig6_tracking_errors_no_disturbance.png' && test -s '${_reproduce_dir}/figures/fig9_tracking_errors_external_disturbance.svg' && test -s '${_reproduce_dir}/traces/paper_4_2_1_no_disturbance__absmc_do__tuned.csv' && test -s '${_reproduce_dir}/traces/paper_4_2_1_no_disturbance__absmc_do__tuned.mat' && test -s '${_reproduce_dir}/gains_tuned.json'")
  set_tests_properties(reproduce_quick_end_to_end PROPERTIES FIXTURES_SETUP reproduce_quick)
  # The report of that run renders cleanly with cmark-gfm (lists, tables, figures, links), and
  # records the version and the commit `hydrosteer --version` prints.
  add_test(NAME report.markdown_renders_cleanly
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_report_markdown.py
                   ${_reproduce_dir}/report.md)
  add_test(NAME report.records_version_and_commit
           COMMAND sh -c "v=$('$<TARGET_FILE:hydrosteer_cli>' --version) && echo \"$v\" && version=$(echo \"$v\" | awk '{print $2}') && commit=$(echo \"$v\" | sed -n 's/.*commit \\([0-9a-zA-Z-]*\\).*/\\1/p') && grep \"Made with hydrosteer $version, commit .$commit.\" '${_reproduce_dir}/report.md'")
  # Its per-scenario tables show metrics.json's simulated and paper values.
  add_test(NAME report.tables_carry_metrics_json
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_report_numbers.py
                   ${_reproduce_dir})
  set_tests_properties(report.markdown_renders_cleanly report.records_version_and_commit
                       report.tables_carry_metrics_json
                       PROPERTIES FIXTURES_REQUIRED reproduce_quick)
endif()
# The checker itself finds each defect it looks for in a report that has them all.
add_test(NAME report.markdown_check_finds_defects
         COMMAND sh -c "/usr/bin/python3 '${CMAKE_CURRENT_SOURCE_DIR}/check_report_markdown.py' '${CMAKE_CURRENT_SOURCE_DIR}/data/defective_report/report.md' > '${CMAKE_CURRENT_BINARY_DIR}/defects.txt'; code=$?; cat '${CMAKE_CURRENT_BINARY_DIR}/defects.txt'; test $code -eq 1 && for d in 'report.md:4: list item not rendered' 'report.md:5: list item not rendered' 'report.md:9: table row rendered as paragraph' 'code block(s) from indented text' 'missing.png does not exist' 'shown.png has no link to figures/shown.svg' 'link figures/missing.svg does not exist' 'not_shown.png is not shown' 'Figure 2 (figures/shown.png) is not referred to'; do grep -qF \"$d\" '${CMAKE_CURRENT_BINARY_DIR}/defects.txt' || { echo \"missed: $d\"; exit 1; }; done")
# ctest -j starts it early (tests/CMakeLists.txt): 93 s under ASan+UBSan.
hydrosteer_discovered_test_properties(Reproduction.QuickRunIsCompleteAndBitIdenticalAcrossThreadCounts
  COST 93)
