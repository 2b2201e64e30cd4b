# hydrosteer::model: parameters, plant physics, design model. Needs Eigen and fmt only.
hydrosteer_add_component(model parameters.cpp plant.cpp design_model.cpp feasibility.cpp)
target_link_libraries(hydrosteer_model PUBLIC Eigen3::Eigen fmt::fmt)
