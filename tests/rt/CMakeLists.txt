# The HIL link and the hardware backends (rt_backends: libsodium, comedilib).
hydrosteer_add_test_suite(rt_link_tests packet_test.cpp secure_link_test.cpp key_file_test.cpp
                          hil_test.cpp hil_fault_test.cpp comedi_test.cpp link_faults_test.cpp)
target_link_libraries(rt_link_tests PRIVATE hydrosteer::rt_backends)
target_compile_definitions(rt_link_tests PRIVATE
  HYDROSTEER_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")
