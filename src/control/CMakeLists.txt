target_sources(hydrosteer PRIVATE
  proportional.cpp
  pid.cpp
  backstepping_core.cpp
  abc.cpp
  absmc_do.cpp
  state_estimator.cpp
  stability_certificate.cpp
  any_controller.cpp)
