# The installed tree works on its own (tests/install/run.sh): `cmake --install` into a scratch
# prefix, then the installed CLI's `reproduce --quick` with its installed report script. About
# 15 s, nearly all of it the report's matplotlib figures; the issue's "done when" (issue 13) is
# exactly this, and the build-tree reproduce test cannot show that an installed CLI finds its
# installed scripts. Packaging, not memory: the sanitizer builds skip it.
if(NOT HYDROSTEER_SANITIZE AND NOT HYDROSTEER_TSAN AND HYDROSTEER_BUILD_APPS)
  add_test(NAME install.installed_cli_runs_its_installed_scripts
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(install.installed_cli_runs_its_installed_scripts PROPERTIES TIMEOUT 300)
endif()
