# `hydrosteer freqresp` through the binary (check_freqresp_cli.py says what each case checks).
if(TARGET hydrosteer_cli)
  # Rig A's logs ship with the identification tests (tests/identify/data), so a clean clone
  # runs the rig-log case too.
  set(_rigdata ${PROJECT_SOURCE_DIR}/tests/identify/data)
  foreach(case valve rig_log rig_identified refused)
    add_test(NAME freqresp.cli_${case}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_freqresp_cli.py
                     $<TARGET_FILE:hydrosteer_cli> ${CMAKE_CURRENT_BINARY_DIR}/work ${case}
                     ${_rigdata} ${HYDROSTEER_RIG_A_IDENTIFIED_DIR}/identified)
    set_tests_properties(freqresp.cli_${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
  endforeach()
  # The model the RigA test fitted (tests/CMakeLists.txt): ctest runs that test first.
  set_tests_properties(freqresp.cli_rig_identified PROPERTIES FIXTURES_REQUIRED rig_a_identified)
endif()
