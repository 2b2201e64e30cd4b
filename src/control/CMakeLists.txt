# hydrosteer::control: the controllers (real-time code). Needs model only.
hydrosteer_add_component(control
  proportional.cpp
  pid.cpp
  backstepping_core.cpp
  abc.cpp
  absmc_do.cpp
  arc_leso.cpp
  command_path.cpp
  measurement_predictor.cpp
  state_estimator.cpp
  stability_certificate.cpp
  any_controller.cpp)
target_link_libraries(hydrosteer_control PUBLIC hydrosteer_model)
