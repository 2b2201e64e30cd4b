# Issue 21's bit-identity test: every shipped scenario's summary.json and trace.csv, and
# `reproduce --quick`'s metrics.json and gains_tuned.json, are the bytes recorded in
# golden.sha256 (the per-build and per-run fields left out: outputs.py says which and why).
# A change of behaviour that is meant regenerates golden.sha256 in a commit of its own.
# About 3 s (11 scenarios and the quick reproduction, measured); not in the sanitizer trees, whose
# slower runs would only repeat the same comparison.
if(TARGET hydrosteer_cli AND NOT HYDROSTEER_SANITIZE AND NOT HYDROSTEER_TSAN)
  add_test(NAME bit_identity.shipped_scenarios_and_reproduce_quick
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/outputs.py
                   $<TARGET_FILE:hydrosteer_cli> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/outputs
                   --check ${CMAKE_CURRENT_SOURCE_DIR}/golden.sha256)
  set_tests_properties(bit_identity.shipped_scenarios_and_reproduce_quick PROPERTIES TIMEOUT 900)
endif()
