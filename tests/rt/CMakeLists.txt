# The HIL link and the DAQ backend (hydrosteer::hil: libsodium; hydrosteer::comedi: comedilib),
# and the runtime's configuration files ([runtime]/[supervisor]/[faults], the comedi rig: io).
hydrosteer_add_test_suite(rt_link_tests packet_test.cpp secure_link_test.cpp key_file_test.cpp
                          hil_test.cpp hil_fault_test.cpp hil_session_fault_test.cpp hil_link_test.cpp
                          comedi_test.cpp
                          link_faults_test.cpp runtime_config_test.cpp)
target_compile_definitions(rt_link_tests PRIVATE
  HYDROSTEER_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")

# The real-time loop, supervisor, fault injection, log, control socket: hydrosteer::rt alone
# (model, control, sim, threads), so `make test-tsan` builds only those layers under TSan.
hydrosteer_add_test_suite(rt_tests clock_test.cpp spsc_ring_test.cpp latency_histogram_test.cpp
                          supervisor_test.cpp loop_test.cpp fault_injection_test.cpp
                          control_socket_test.cpp soak_test.cpp log_durability_test.cpp
                          COMPONENTS hydrosteer::rt)

# The browser panel's server (hydrosteer::panel, civetweb) against a real session: token,
# loopback and POST rules, the stream's rate, malformed frames and a connection storm.
# The plant side's panel (plant-server --panel) against a lockstep HIL session (hydrosteer::hil).
hydrosteer_add_test_suite(rt_panel_tests panel_test.cpp COMPONENTS hydrosteer::panel hydrosteer::hil)

# End-to-end through the binary: `run` on the sim backend writes simulate's trace byte for byte;
# a bad --fault exits 2 and creates nothing; `ctl` against a running loop.
if(TARGET hydrosteer_cli)
  set(cli $<TARGET_FILE:hydrosteer_cli>)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/cli_out)
  set(config ${CMAKE_CURRENT_SOURCE_DIR}/data/run_absmc_1s.toml)
  add_test(NAME cli.run_sim_backend_writes_simulates_trace
           COMMAND sh -c "rm -rf '${out}/run' '${out}/sim' && '${cli}' run --config '${config}' --out '${out}/run' && '${cli}' simulate --config '${config}' --trace all --out '${out}/sim' && cmp '${out}/run/trace.csv' '${out}/sim/trace.csv' && test -s '${out}/run/trace.mat' && grep -q '\"log_records_lost\": 0' '${out}/run/rt_stats.json' && grep -Eq '\"git_commit\": \"([0-9a-f]{40}(-dirty)?|unknown)\"' '${out}/run/rt_stats.json'")
  add_test(NAME cli.run_bad_fault_exits_2_and_writes_nothing
           COMMAND sh -c "rm -rf '${out}/badfault'; '${cli}' run --duration 1 --fault 'sensor_nan:chanel=position' --out '${out}/badfault' 2>'${out}.err'; code=$?; cat '${out}.err'; test $code -eq 2 && grep -q 'chanel' '${out}.err' && test ! -e '${out}/badfault'")
  # The OS options run takes on the command line are checked by their [runtime] table rows, with
  # the loader's words (the one rule: io::set_runtime_option); --duration by sim::whole_periods.
  # Exit 2, nothing created.
  add_test(NAME cli.run_options_are_checked_by_the_runtime_table
           COMMAND sh -c "rm -rf '${out}/opts'; for a in '--fifo-priority 100' '--cpu 5000' '--overrun-policy bogus' '--duration 0.0015'; do '${cli}' run $a --out '${out}/opts' 2>'${out}.opts.err'; code=$?; cat '${out}.opts.err'; test $code -eq 2 || exit 1; test ! -e '${out}/opts' || exit 1; done; '${cli}' run --fifo-priority 100 2>&1 | grep -q '^error: --fifo-priority: runtime.fifo_priority: 100 is out of range: must be an integer in \\[0, 99\\]' && '${cli}' run --cpu 5000 2>&1 | grep -q 'runtime.cpu: 5000 is out of range: must be an integer in \\[-1, 1023\\]' && '${cli}' run --overrun-policy bogus 2>&1 | grep -q \"runtime.overrun_policy: 'bogus' is not a valid choice; valid: continue, skip, stop_safely\" && '${cli}' run --duration 0.0015 --set simulation.control_period_s=0.001 2>&1 | grep -q '^error: --duration: 0.0015 s is not a whole number of control periods'")
  # The panel in headless Chromium (Selenium): scope, gains, fault, clear, stop, token; its
  # screenshot is the artefact panel_browser/panel_screenshot.png. Exit 77: Chromium absent.
  add_test(NAME panel.browser_drives_a_running_loop
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/panel_browser_test.py ${cli}
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/panel_browser)
  set_tests_properties(panel.browser_drives_a_running_loop PROPERTIES TIMEOUT 400
                       SKIP_RETURN_CODE 77)
  add_test(NAME cli.ctl_talks_to_a_running_loop
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/ctl_cli_test.sh ${cli} ${out}/ctl)
# The lockstep HIL run through the command line equals `simulate` bit for bit (plant-server on
# 127.0.0.1, bounded by timeouts; the script stops it).
  add_test(NAME hil_lockstep_equals_simulate
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/hil_lockstep_cli_test.sh
                   $<TARGET_FILE:hydrosteer_cli> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/hil_lockstep)
  set_tests_properties(hil_lockstep_equals_simulate PROPERTIES TIMEOUT 300)
# Refused runs exit 2 and create nothing; the HIL link through the CLI ends on time through lost
# packets and a killed plant-server; an interrupted run says so.
  add_test(NAME cli.run_refusals_exit_2_and_create_no_out
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_refusals_cli_test.sh
                   $<TARGET_FILE:hydrosteer_cli> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/run_refusals)
  add_test(NAME cli.hil_link_ends_on_time_and_interrupts_are_reported
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/hil_link_cli_test.sh
                   $<TARGET_FILE:hydrosteer_cli> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/hil_link_cli)
  set_tests_properties(cli.hil_link_ends_on_time_and_interrupts_are_reported PROPERTIES TIMEOUT 300)
endif()
