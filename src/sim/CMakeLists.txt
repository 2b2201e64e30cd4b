# hydrosteer::sim: references, disturbances, sensors, the simulator and its trace recorder (with
# its budget), the scenario and its validate(), and the one assembly (scenario -> simulator +
# controller). Needs control only; the CVODE reference integrator is injected (hydrosteer::cvode).
hydrosteer_add_component(sim reference.cpp disturbance.cpp sensors.cpp simulator.cpp trace.cpp
                         run_budget.cpp assembly.cpp scenario.cpp scenario_fields.cpp
                         identify_spec.cpp)
target_link_libraries(hydrosteer_sim PUBLIC hydrosteer_control)
