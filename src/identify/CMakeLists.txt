# hydrosteer::identify: system identification on in-memory logs (docs/identification.md):
# the multiple-shooting prediction-error fit with its uncertainty and identifiability findings,
# the free-run replay and its fit measures, the excitation design. Adds Ceres Solver and FFTW
# (both private).
find_package(Ceres REQUIRED)
hydrosteer_add_component(identify
  segment_model.cpp estimator.cpp excitation_spectrum.cpp replay.cpp excitation.cpp)
target_link_libraries(hydrosteer_identify PUBLIC hydrosteer_analysis
  PRIVATE Ceres::ceres PkgConfig::FFTW3)
