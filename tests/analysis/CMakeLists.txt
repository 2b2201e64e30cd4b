# analysis tests are listed here as they land
hydrosteer_add_test_suite(analysis_tests batch_test.cpp metrics_test.cpp experiment_test.cpp tuning_test.cpp)
