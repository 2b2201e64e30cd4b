# analysis layer sources are added here as they land
target_sources(hydrosteer PRIVATE feasibility.cpp)  # reference feasibility (physics)
target_sources(hydrosteer PRIVATE metrics.cpp cutting_load.cpp paper_scenarios.cpp experiment.cpp tuning.cpp paper_results.cpp reproduction.cpp reproduction_json.cpp)  # experiments
target_sources(hydrosteer PRIVATE batch.cpp)  # parallel reproducible batches (perf)
target_sources(hydrosteer PRIVATE decay_ratio_tuning.cpp)  # attenuation-curve PID tuning (control)
