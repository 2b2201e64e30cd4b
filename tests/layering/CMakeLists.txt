# The layer order the build stands on (docs/architecture.md, "Layers"): a file that includes a
# header of a layer above its own fails this test. The second test proves the check can fail.
# src/rt holds three components (rt, hil, comedi): their source lists, as the build has them,
# tell the check which rt/ files are the link's and the DAQ's.
set(_sublayers)
foreach(component IN ITEMS hil comedi panel)
  get_target_property(_sources hydrosteer_${component} SOURCES)
  list(JOIN _sources "," _joined)
  list(APPEND _sublayers --sublayer "rt/${component}=${_joined}")
endforeach()
add_test(NAME layering.no_upward_includes
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${PROJECT_SOURCE_DIR}
                 ${_sublayers})
add_test(NAME layering.detects_a_planted_upward_include
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py --self-test)

# Downstream projects against an installed prefix: control+sim, and rt+hil+comedi, link none of
# SUNDIALS, NLopt, matio or TBB; the full export still works. Three small configure+builds:
# about 20 s with a warm ccache, 45 s cold. It checks packaging and link lines, not memory, so
# the sanitizer builds (make test-asan, which would build the consumers with -fsanitize) skip it.
if(NOT HYDROSTEER_SANITIZE AND NOT HYDROSTEER_TSAN)
  add_test(NAME install.consumer_links_control_and_sim_only
           COMMAND sh ${PROJECT_SOURCE_DIR}/tests/consumer/run.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR}/tests/consumer ${CMAKE_CURRENT_BINARY_DIR}/consumer)
  set_tests_properties(install.consumer_links_control_and_sim_only PROPERTIES TIMEOUT 300)
endif()
