hydrosteer_add_test_suite(sim_tests simulator_test.cpp sensors_test.cpp hot_path_allocation_test.cpp
                          scenario_fields_test.cpp
                          integrator_test.cpp plant_step_test.cpp run_budget_test.cpp
                          latency_test.cpp)
