target_sources(hydrosteer PRIVATE reference.cpp disturbance.cpp sensors.cpp simulator.cpp assembly.cpp)
target_sources(hydrosteer PRIVATE trace.cpp run_budget.cpp)  # the trace recorder, its budget
