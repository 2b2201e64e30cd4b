target_sources(hydrosteer PRIVATE parameters.cpp plant.cpp design_model.cpp feasibility.cpp)
