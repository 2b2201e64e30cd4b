# hydrosteer::analysis: experiments, metrics, tuning, batches. Adds TBB and NLopt (private).
hydrosteer_add_component(analysis
  feasibility.cpp              # reference feasibility (physics)
  metrics.cpp cutting_load.cpp paper_scenarios.cpp experiment.cpp tuning.cpp paper_results.cpp
  realistic_comparison.cpp
  reproduction.cpp reproduction_json.cpp  # experiments
  stability_report.cpp         # `check gains` text
  sampled_loop.cpp             # linearised one-period map of the sampled loop
  batch.cpp interleaved.cpp    # parallel reproducible batches, interleaved runs (perf)
  preflight.cpp                # a run's budget and feasibility before it starts
  decay_ratio_tuning.cpp)      # attenuation-curve PID tuning (control)
target_link_libraries(hydrosteer_analysis PUBLIC hydrosteer_sim hydrosteer_cvode
  PRIVATE TBB::tbb NLopt::nlopt $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
