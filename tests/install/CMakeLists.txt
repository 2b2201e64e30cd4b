# The installed tree works on its own (tests/install/run.sh): `cmake --install` into a scratch
# prefix, then the installed CLI's `reproduce --quick` with its installed report script, and
# (when built) the installed Python module running a scenario. About
# 15 s, nearly all of it the report's matplotlib figures; the issue's "done when" (issue 13) is
# exactly this, and the build-tree reproduce test cannot show that an installed CLI finds its
# installed scripts. Packaging, not memory: the sanitizer builds skip it.
if(NOT HYDROSTEER_SANITIZE AND NOT HYDROSTEER_TSAN AND HYDROSTEER_BUILD_APPS)
  add_test(NAME install.installed_cli_and_python_module_run_from_the_prefix
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/work $<BOOL:${HYDROSTEER_BUILD_PYTHON}>)
  set_tests_properties(install.installed_cli_and_python_module_run_from_the_prefix PROPERTIES TIMEOUT 300)
endif()
