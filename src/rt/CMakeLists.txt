# The real-time runtime's link and hardware backends. libsodium (the HIL link's AEAD) and
# comedilib (DAQ boards) are linked here only, privately: nothing in model/control/sim sees them.
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
pkg_check_modules(COMEDI REQUIRED IMPORTED_TARGET comedilib)

add_library(hydrosteer_rt_backends STATIC
  packet.cpp key_file.cpp secure_link.cpp udp_socket.cpp link_faults.cpp
  plant_server.cpp hil_backend.cpp comedi_backend.cpp)
add_library(hydrosteer::rt_backends ALIAS hydrosteer_rt_backends)
target_link_libraries(hydrosteer_rt_backends
  PUBLIC hydrosteer::hydrosteer
  PRIVATE PkgConfig::SODIUM PkgConfig::COMEDI
          $<BUILD_INTERFACE:hydrosteer_warnings> $<BUILD_INTERFACE:hydrosteer_sanitizers>)
set_target_properties(hydrosteer_rt_backends PROPERTIES POSITION_INDEPENDENT_CODE ON)
