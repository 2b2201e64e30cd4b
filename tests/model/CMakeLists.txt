hydrosteer_add_test_suite(model_tests valve_test.cpp plant_physics_test.cpp design_model_test.cpp
                          feasibility_test.cpp parameter_table_test.cpp)
