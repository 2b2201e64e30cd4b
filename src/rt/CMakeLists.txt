# The real-time runtime's link and hardware backends. libsodium (the HIL link's AEAD) and
# comedilib (DAQ boards) are linked here only, privately: nothing in model/control/sim sees them.
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
pkg_check_modules(COMEDI REQUIRED IMPORTED_TARGET comedilib)

add_library(hydrosteer_rt_backends STATIC
  packet.cpp key_file.cpp secure_link.cpp udp_socket.cpp link_faults.cpp
  plant_server.cpp hil_backend.cpp comedi_backend.cpp)
add_library(hydrosteer::rt_backends ALIAS hydrosteer_rt_backends)
target_link_libraries(hydrosteer_rt_backends
  PUBLIC hydrosteer::hydrosteer hydrosteer::rt
  PRIVATE PkgConfig::SODIUM PkgConfig::COMEDI
          $<BUILD_INTERFACE:hydrosteer_warnings> $<BUILD_INTERFACE:hydrosteer_sanitizers>)
set_target_properties(hydrosteer_rt_backends PROPERTIES POSITION_INDEPENDENT_CODE ON)

# hydrosteer::rt: the real-time runtime (loop, supervisor, fault injection, lossless log,
# control socket, sim backend). Depends on control and sim only; no NLopt, SUNDIALS calls or
# matio here (the sim backend steps with the simulator's RK4).
add_library(hydrosteer_rt
  latency_histogram.cpp
  realtime_setup.cpp
  supervisor.cpp
  faults.cpp
  sim_backend.cpp
  loop.cpp
  log_writer.cpp
  log_convert.cpp
  control_server.cpp
  session.cpp
  probe.cpp)
add_library(hydrosteer::rt ALIAS hydrosteer_rt)
find_package(Threads REQUIRED)
target_link_libraries(hydrosteer_rt
  PUBLIC hydrosteer::hydrosteer nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE $<BUILD_INTERFACE:hydrosteer_warnings> $<BUILD_INTERFACE:hydrosteer_sanitizers>)
set_target_properties(hydrosteer_rt PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME rt)
