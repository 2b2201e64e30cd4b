# The real-time layer: three components, none of which links NLopt, SUNDIALS, matio or TBB.
#   hydrosteer::rt      the runtime: fixed-rate loop, supervisor, fault injection, sim backend,
#                       lossless log (SPSC ring, writer thread, conversion to a sim trace and
#                       rt_trace.csv / rt_stats.json), control socket, session, probe.
#                       sim + threads (the sim backend steps with the simulator's RK4; CVODE is
#                       not real-time and not linked here), nlohmann-json (header-only).
#   hydrosteer::hil     the HIL link: packets, pre-shared key, the AEAD secure link (libsodium),
#                       UDP socket, packet faults, plant server, HIL backend.
#   hydrosteer::comedi  the DAQ backend (comedilib).
# Which files belong to which is also what tests/layering checks includes against (it is handed
# these source lists), so a runtime file cannot come to include the link or the DAQ.
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
pkg_check_modules(COMEDI REQUIRED IMPORTED_TARGET comedilib)
find_package(Threads REQUIRED)

hydrosteer_add_component(rt
  clock.cpp latency_histogram.cpp realtime_setup.cpp supervisor.cpp faults.cpp sim_backend.cpp loop.cpp
  log_writer.cpp log_convert.cpp control_server.cpp session.cpp probe.cpp)
# nlohmann-json is header-only but PUBLIC: rt/session.hpp includes it.
target_link_libraries(hydrosteer_rt PUBLIC hydrosteer_sim Threads::Threads nlohmann_json::nlohmann_json)

hydrosteer_add_component(hil
  packet.cpp key_file.cpp secure_link.cpp udp_socket.cpp link_faults.cpp plant_server.cpp
  hil_backend.cpp)
target_link_libraries(hydrosteer_hil PUBLIC hydrosteer_rt PRIVATE PkgConfig::SODIUM)

hydrosteer_add_component(comedi comedi_backend.cpp)
target_link_libraries(hydrosteer_comedi PUBLIC hydrosteer_rt PRIVATE PkgConfig::COMEDI)

#   hydrosteer::panel   the browser instrument panel of a running loop (rt/panel.hpp): civetweb
#                       (HTTP + WebSocket, Debian libcivetweb-dev); the page's plots are
#                       dygraphs (libjs-dygraphs), read from /usr/share/javascript at run time.
# Debian 12's civetweb-config.cmake cannot be used (it names /usr/bin/civetweb, which no package
# installs) and there is no civetweb.pc: the header and the library are found directly.
find_path(CIVETWEB_INCLUDE_DIR civetweb.h REQUIRED)
find_library(CIVETWEB_LIBRARY civetweb REQUIRED)
hydrosteer_add_component(panel panel_server.cpp panel_page.cpp)
target_include_directories(hydrosteer_panel SYSTEM PRIVATE ${CIVETWEB_INCLUDE_DIR})
target_link_libraries(hydrosteer_panel PUBLIC hydrosteer_rt PRIVATE ${CIVETWEB_LIBRARY})
