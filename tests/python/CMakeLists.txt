# The Python module's tests (unittest, Debian's /usr/bin/python3), one CTest per file so they
# run in parallel. They compare the module against the CLI's own outputs (trace.csv,
# summary.json, error messages), so they need both. About 1-2 s each.
file(GLOB _python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test_file IN LISTS _python_tests)
  get_filename_component(_name ${test_file} NAME_WE)
  add_test(NAME python.${_name}
           COMMAND /usr/bin/python3 -m unittest -v ${_name}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.${_name} PROPERTIES ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;HYDROSTEER_SOURCE_DIR=${PROJECT_SOURCE_DIR};HYDROSTEER_CLI=$<TARGET_FILE:hydrosteer_cli>;MPLBACKEND=Agg")
endforeach()

# examples/python/fig6.py (the README's Python example) runs and writes a PNG.
set(_fig6 ${CMAKE_CURRENT_BINARY_DIR}/fig6.png)
add_test(NAME python.example_fig6
         COMMAND sh -c "rm -f '${_fig6}' && /usr/bin/python3 '${PROJECT_SOURCE_DIR}/examples/python/fig6.py' '${_fig6}' && head -c 4 '${_fig6}' | grep -q PNG")
set_tests_properties(python.example_fig6 PROPERTIES ENVIRONMENT
  "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
