# hydrosteer::analysis: experiments, metrics, tuning, batches. Adds TBB and NLopt (private).
hydrosteer_add_component(analysis
  feasibility.cpp              # reference feasibility (physics)
  metrics.cpp step_response.cpp cutting_load.cpp paper_scenarios.cpp experiment.cpp tuning.cpp paper_results.cpp
  realistic_comparison.cpp
  uncertainty_comparison.cpp
  reproduction.cpp reproduction_json.cpp  # experiments
  stability_report.cpp         # `check gains` text
  sampled_loop.cpp             # linearised one-period map of the sampled loop
  linearised_loop.cpp          # ... as a discrete state-space model (export, Bode)
  frequency_response.cpp frequency_response_multisine.cpp  # stepped sine, multisine
  frequency_response_json.cpp
  spectral_estimate.cpp        # H1 and coherence from measured data
  fft.cpp                      # FFTW, private
  batch.cpp interleaved.cpp    # parallel reproducible batches, interleaved runs (perf)
  preflight.cpp                # a run's budget and feasibility before it starts
  decay_ratio_tuning.cpp)      # attenuation-curve PID tuning (control)
target_link_libraries(hydrosteer_analysis PUBLIC hydrosteer_sim hydrosteer_cvode
  PRIVATE TBB::tbb NLopt::nlopt PkgConfig::FFTW3 $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
