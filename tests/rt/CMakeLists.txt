# The HIL link and the hardware backends (rt_backends: libsodium, comedilib).
hydrosteer_add_test_suite(rt_link_tests packet_test.cpp secure_link_test.cpp key_file_test.cpp
                          hil_test.cpp hil_fault_test.cpp comedi_test.cpp link_faults_test.cpp)
target_link_libraries(rt_link_tests PRIVATE hydrosteer::rt_backends)
target_compile_definitions(rt_link_tests PRIVATE
  HYDROSTEER_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")

# The real-time loop, supervisor, fault injection, log, control socket (hydrosteer::rt).
hydrosteer_add_test_suite(rt_tests spsc_ring_test.cpp latency_histogram_test.cpp
                          supervisor_test.cpp loop_test.cpp fault_injection_test.cpp
                          control_socket_test.cpp runtime_config_test.cpp soak_test.cpp)
target_link_libraries(rt_tests PRIVATE hydrosteer::rt)
