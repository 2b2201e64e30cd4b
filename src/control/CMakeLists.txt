target_sources(hydrosteer PRIVATE proportional.cpp)
