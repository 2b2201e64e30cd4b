# The layer order the build stands on (docs/architecture.md, "Layers"): a file that includes a
# header of a layer above its own fails this test. The second test proves the check can fail.
add_test(NAME layering.no_upward_includes
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME layering.detects_a_planted_upward_include
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py --self-test)

# A downstream project against an installed prefix: control+sim alone link none of SUNDIALS,
# NLopt, matio or TBB; the full export still works. About 30 s (two small configure+builds).
if(HYDROSTEER_SANITIZE)
  set(_consumer_flags "-fsanitize=address,undefined")
endif()
add_test(NAME install.consumer_links_control_and_sim_only
         COMMAND sh ${PROJECT_SOURCE_DIR}/tests/consumer/run.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR}/tests/consumer ${CMAKE_CURRENT_BINARY_DIR}/consumer
                 "${_consumer_flags}")
set_tests_properties(install.consumer_links_control_and_sim_only PROPERTIES TIMEOUT 300)
