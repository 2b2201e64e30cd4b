# analysis layer sources are added here as they land
target_sources(hydrosteer PRIVATE batch.cpp)  # parallel reproducible batches (perf)
