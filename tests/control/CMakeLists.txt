hydrosteer_add_test_suite(control_tests
  proportional_test.cpp
  gain_tables_test.cpp
  robustness_test.cpp
  signal_math_test.cpp
  state_estimation_test.cpp
  stability_certificate_test.cpp
  controller_state_test.cpp
  gain_mailbox_test.cpp
  closed_loop_test.cpp
  pid_test.cpp
  absmc_do_test.cpp
  abc_test.cpp
  arc_leso_test.cpp
  dropped_sample_test.cpp
  measurement_predictor_test.cpp
  decay_ratio_tuning_test.cpp)
find_package(Threads REQUIRED)
target_link_libraries(control_tests PRIVATE Threads::Threads)
