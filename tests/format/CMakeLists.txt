# The formatting check (.clang-format, scripts/check_format.sh, run first by .ci/run): the lines
# changed since the formatting base are formatted, and a planted misformatted line makes the
# check fail (so the first test can fail too). Once per configuration: the sanitizer trees build
# the same sources, so they skip it.
if(HYDROSTEER_SANITIZE OR HYDROSTEER_TSAN)
  return()
endif()
add_test(NAME format.changed_lines_are_formatted
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_format.sh
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME format.detects_a_planted_misformatted_line
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_format_selftest.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(format.changed_lines_are_formatted format.detects_a_planted_misformatted_line
                     PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
