# GNU Octave (octave, octave-control: scripts/install-deps.sh) as a MATLAB-compatible client:
# the exported linearised loop's margin and Bode response, and both trace.mat versions
# (octave_client.py says what is checked). Reported as skipped, with the reason, when Octave or
# its control package is missing.
if(TARGET hydrosteer_cli)
  add_test(NAME octave.margin_bode_and_trace_mat
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/octave_client.py
                   $<TARGET_FILE:hydrosteer_cli> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(octave.margin_bode_and_trace_mat PROPERTIES SKIP_RETURN_CODE 77
                       TIMEOUT 600)
endif()
