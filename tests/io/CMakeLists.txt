hydrosteer_add_test_suite(io_tests
  trace_test.cpp csv_reader_test.cpp malformed_config_test.cpp round_trip_test.cpp
  writers_test.cpp docs_test.cpp robustness_test.cpp
  gains_file_test.cpp scenario_tables_test.cpp scenario_toml_test.cpp
  overrides_test.cpp frequency_response_writers_test.cpp
  identify_table_test.cpp)
# writers_test.cpp writes value trees through io's private mat_file.hpp (the matio plug-in).
target_include_directories(io_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/io)
# The writer tests read the .mat files back with matio and parse JSON themselves; the scenario
# tables test parses the exported TOML with toml++.
target_link_libraries(io_tests PRIVATE PkgConfig::MATIO nlohmann_json::nlohmann_json
                                       tomlplusplus::tomlplusplus)
target_compile_definitions(io_tests PRIVATE
  HYDROSTEER_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")

# robustness_test.cpp starts the CLI as a child process (signals, file size limits).
if(TARGET hydrosteer_cli)
  add_dependencies(io_tests hydrosteer_cli)
  target_compile_definitions(io_tests PRIVATE HYDROSTEER_CLI_PATH="$<TARGET_FILE:hydrosteer_cli>")
endif()

# End-to-end: the built binary, its exit codes and its outputs (docs/cli.md).
if(TARGET hydrosteer_cli)
  set(cli $<TARGET_FILE:hydrosteer_cli>)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/cli_out)
  set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)
  add_test(NAME cli.simulate_nominal_writes_outputs
           COMMAND sh -c "rm -rf '${out}/nominal' && '${cli}' simulate --trace all --out '${out}/nominal' && test -s '${out}/nominal/trace.csv' && test -s '${out}/nominal/trace.mat' && test -s '${out}/nominal/summary.json'")
  add_test(NAME cli.simulate_open_loop_writes_outputs
           COMMAND sh -c "rm -rf '${out}/open_loop' && '${cli}' simulate --config '${PROJECT_SOURCE_DIR}/scenarios/open_loop.toml' --out '${out}/open_loop' && grep -q '\"open_loop\"' '${out}/open_loop/summary.json'")
  add_test(NAME cli.malformed_config_exits_2_and_writes_nothing
           COMMAND sh -c "rm -rf '${out}/bad'; '${cli}' simulate --config '${data}/misspelt_key.toml' --out '${out}/bad' 2>'${out}.err'; code=$?; grep -q 'misspelt_key.toml:3:1: plant.cylinder.strok_m' '${out}.err' && test $code -eq 2 && test ! -e '${out}/bad'")
  add_test(NAME cli.check_default_is_infeasible_exit_1
           COMMAND sh -c "'${cli}' check > '${out}.check'; code=$?; cat '${out}.check'; test $code -eq 1 && grep -q '0.1 m, 1 Hz' '${out}.check' && grep -q 'Conclusion: INFEASIBLE' '${out}.check'")
  # matio (HDF5, curl, OpenSSL, LDAP, ...) is not part of the executable: --help loads no libmatio,
  # and simulate, which writes trace.mat, loads it only as a dependency of the dlopen'ed plug-in.
  add_test(NAME cli.matio_is_loaded_only_by_the_plugin
           COMMAND sh -c "if ldd '${cli}' | grep -E 'libmatio|libhdf5'; then echo 'the CLI links matio'; exit 1; fi; LD_DEBUG=files '${cli}' --help 2>'${out}.help.ld' >/dev/null || exit 1; if grep libmatio '${out}.help.ld'; then echo '--help loaded matio'; exit 1; fi; rm -rf '${out}/plugin'; LD_DEBUG=files '${cli}' simulate --out '${out}/plugin' 2>'${out}.sim.ld' >/dev/null || exit 1; grep -E 'file=libmatio[^;]*; *needed by .*libhydrosteer_matio.so' '${out}.sim.ld' || { echo 'libmatio not loaded through the plug-in'; exit 1; }; if grep -E 'file=libmatio[^;]*; *needed by .*bin/hydrosteer ' '${out}.sim.ld'; then exit 1; fi; test -s '${out}/plugin/trace.mat'")
  # Without its plug-in, simulate fails before leaving any output behind, and says why.
  add_test(NAME cli.missing_mat_plugin_is_an_output_error
           COMMAND sh -c "rm -rf '${out}/noplugin'; HYDROSTEER_MATIO_PLUGIN='${out}/no_such_plugin.so' '${cli}' simulate --out '${out}/noplugin' 2>'${out}.noplugin'; code=$?; cat '${out}.noplugin'; test $code -eq 2 && grep -q 'matio plug-in' '${out}.noplugin' && grep -q 'no_such_plugin.so' '${out}.noplugin' && test ! -e '${out}/noplugin'")
  # --set KEY=VALUE gives the same run as a file stating the key: the summaries are identical
  # (but for the budget's estimated run time, which is measured).
  set(nominal ${PROJECT_SOURCE_DIR}/scenarios/nominal.toml)
  add_test(NAME cli.set_equals_file
           COMMAND sh -c "rm -rf '${out}/set_a' '${out}/set_b' && { cat '${nominal}'; printf '[plant.load]\\nmass_kg = 120.0\\n'; } > '${out}.mass120.toml' && '${cli}' simulate --config '${nominal}' --set plant.load.mass_kg=120 --trace none --out '${out}/set_a' && '${cli}' simulate --config '${out}.mass120.toml' --trace none --out '${out}/set_b' && grep -q '\"mass_kg\": 120.0' '${out}/set_a/summary.json' && grep -v estimated_run_time_s '${out}/set_a/summary.json' > '${out}.a' && grep -v estimated_run_time_s '${out}/set_b/summary.json' > '${out}.b' && cmp '${out}.a' '${out}.b'")
  # A misspelt --set key exits 2 with the file's unknown-key message (did-you-mean, the valid
  # keys), placed at the option; an out-of-bounds value gives the bounds message; nothing written.
  add_test(NAME cli.set_unknown_key_exits_2
           COMMAND sh -c "rm -rf '${out}/set_bad_key'; '${cli}' simulate --set plant.load.mas_kg=1 --out '${out}/set_bad_key' 2>'${out}.set_key.err'; code=$?; cat '${out}.set_key.err'; test $code -eq 2 && grep -q \"^error: --set plant.load.mas_kg=1: plant.load.mas_kg: unknown key; did you mean 'mass_kg'? valid: mass_kg, \" '${out}.set_key.err' && test ! -e '${out}/set_bad_key'")
  add_test(NAME cli.set_out_of_bounds_exits_2
           COMMAND sh -c "rm -rf '${out}/set_bad_bounds'; '${cli}' simulate --set plant.load.mass_kg=-1 --out '${out}/set_bad_bounds' 2>'${out}.set_bounds.err'; code=$?; cat '${out}.set_bounds.err'; test $code -eq 2 && grep -q '^error: --set plant.load.mass_kg=-1: plant.load.mass_kg: -1 is out of range: must be a finite value in (0, inf) kg' '${out}.set_bounds.err' && test ! -e '${out}/set_bad_bounds'")
  # check and run take --set too, with the same messages.
  add_test(NAME cli.check_and_run_take_set
           COMMAND sh -c "'${cli}' check --set plant.load.mass_kg=120 | grep -q ', --set plant.load.mass_kg=120' || exit 1; '${cli}' check --set plant.load.mas_kg=1 2>&1 | grep -q \"did you mean 'mass_kg'\" || exit 1; rm -rf '${out}/run_set'; '${cli}' run --duration 0.1 --set plant.load.mas_kg=1 --out '${out}/run_set' 2>&1 | grep -q '^error: --set plant.load.mas_kg=1: plant.load.mas_kg: unknown key' || exit 1; test ! -e '${out}/run_set'")
  # Issue 22 item 13: a strongly damped fast spool (zeta 5 at 1500 rad/s: a pole at -14 848 1/s)
  # is a stiff mode the sub-step rule and check count: simulate stays finite with the default
  # sub-steps; check names the spool, and FAILs (exit 1) when adaptive sub-steps are off.
  add_test(NAME cli.fast_overdamped_spool_is_counted_by_simulate_and_check
           COMMAND sh -c "rm -rf '${out}/spool'; '${cli}' simulate --config nominal --set plant.valve.dynamics=second_order --set plant.valve.natural_frequency_rad_per_s=1500 --set plant.valve.damping_ratio=5 --trace none --out '${out}/spool' || exit 1; grep -q '\"status\": \"completed\"' '${out}/spool/summary.json' || exit 1; '${cli}' check --config nominal --set plant.valve.dynamics=second_order --set plant.valve.natural_frequency_rad_per_s=1500 --set plant.valve.damping_ratio=5 > '${out}.spool_ok'; code=$?; cat '${out}.spool_ok'; test $code -eq 0 && grep -q 'ok: plant step: the spool.s mode (14848 1/s)' '${out}.spool_ok' || exit 1; '${cli}' check --config nominal --set plant.valve.dynamics=second_order --set plant.valve.natural_frequency_rad_per_s=1500 --set plant.valve.damping_ratio=5 --set simulation.adaptive_substeps=false > '${out}.spool_fail'; code=$?; cat '${out}.spool_fail'; test $code -eq 1 && grep -q 'FAIL: plant step: the spool.s mode' '${out}.spool_fail' && grep -q 'Conclusion: INFEASIBLE: the plant step is too long' '${out}.spool_fail'")
  # Issue 22 item 14: a spring load without leakage has a 1 Hz amplitude, not 0 mm.
  add_test(NAME cli.check_spring_load_without_leakage_has_a_1Hz_amplitude
           COMMAND sh -c "'${cli}' check --config nominal --set plant.load.stiffness_N_per_m=2e5 --set plant.cylinder.internal_leakage_m3_per_s_Pa=0 --set plant.cylinder.external_leakage_m3_per_s_Pa=0 > '${out}.spring'; cat '${out}.spring'; grep 'largest 1 Hz sine amplitude' '${out}.spring' | awk '{ exit !($6 > 30) }'")
  # --config - reads the scenario from stdin: the same summary as the file.
  add_test(NAME cli.config_stdin_equals_file
           COMMAND sh -c "rm -rf '${out}/stdin_a' '${out}/stdin_b' && '${cli}' simulate --config - --trace none --out '${out}/stdin_a' < '${nominal}' && '${cli}' simulate --config '${nominal}' --trace none --out '${out}/stdin_b' && grep -v estimated_run_time_s '${out}/stdin_a/summary.json' > '${out}.sa' && grep -v estimated_run_time_s '${out}/stdin_b/summary.json' > '${out}.sb' && cmp '${out}.sa' '${out}.sb' && printf '[plant.load]\\nmas_kg = 1\\n' | '${cli}' simulate --config - --out '${out}/stdin_c' 2>&1 | grep -q '^error: <stdin>:2:1: plant.load.mas_kg: unknown key'")
  # --trace none writes summary.json only; the default is mat; csv writes trace.csv whose
  # leading '# ' lines carry the version, the commit and the resolved scenario.
  add_test(NAME cli.trace_formats
           COMMAND sh -c "rm -rf '${out}/tr_none' '${out}/tr_default' '${out}/tr_csv' && '${cli}' simulate --trace none --out '${out}/tr_none' && test \"$(ls '${out}/tr_none')\" = summary.json && '${cli}' simulate --out '${out}/tr_default' && test \"$(ls '${out}/tr_default' | tr '\\n' ' ')\" = 'summary.json trace.mat ' && '${cli}' simulate --trace csv --out '${out}/tr_csv' && test \"$(ls '${out}/tr_csv' | tr '\\n' ' ')\" = 'summary.json trace.csv ' && head -1 '${out}/tr_csv/trace.csv' | grep -q '^# hydrosteer ${PROJECT_VERSION} (commit ' && grep -q '^# type = .absmc-do.' '${out}/tr_csv/trace.csv' && grep -q '^time_s,' '${out}/tr_csv/trace.csv'")
  # simulate without arguments: the paper's main result (ABSMC-DO, 4.2.1, feasible reference,
  # no warning), sub-millimetre tracking; summary.json records version, commit and NRMSE.
  add_test(NAME cli.simulate_default_is_paper_main_result
           COMMAND sh -c "rm -rf '${out}/default' && '${cli}' simulate --trace none --out '${out}/default' 2>'${out}.default.err' && test ! -s '${out}.default.err' && grep -q '\"name\": \"paper_4_2_1_no_disturbance\"' '${out}/default/summary.json' && grep -q '\"controller\": \"absmc-do\"' '${out}/default/summary.json' && grep -q '\"feasible\": true' '${out}/default/summary.json' && grep -q '\"warnings\": \\[\\]' '${out}/default/summary.json' && grep -q '\"git_commit\": \"' '${out}/default/summary.json' && grep -q '\"nrmse\": ' '${out}/default/summary.json'")
  # A saturated run (a 200 mm sine the valve cannot follow) warns on stderr and in summary.json.
  add_test(NAME cli.saturated_run_warns
           COMMAND sh -c "rm -rf '${out}/sat' && '${cli}' simulate --config '${nominal}' --set reference.amplitude_m=0.2 --trace none --out '${out}/sat' 2>'${out}.sat.err'; code=$?; cat '${out}.sat.err'; test $code -eq 0 && grep -q '^warning: the command was saturated during' '${out}.sat.err' && grep -q 'the command was saturated during' '${out}/sat/summary.json'")
  # --controller X runs X with the paper's printed gains (PID kp = 0.0005 V/m); --gains FILE
  # takes the controller of that type from a gains file.
  add_test(NAME cli.controller_paper_gains_and_gains_file
           COMMAND sh -c "rm -rf '${out}/pid_paper' '${out}/pid_file' && '${cli}' simulate --controller pid --trace none --out '${out}/pid_paper' && grep -q '\"proportional_V_per_m\": 0.0005' '${out}/pid_paper/summary.json' && printf '{\"controllers\": [{\"type\": \"abc\"}, {\"type\": \"pid\", \"proportional_V_per_m\": 1234.5}]}' > '${out}.gains.json' && '${cli}' simulate --controller pid --gains '${out}.gains.json' --trace none --out '${out}/pid_file' && grep -q '\"proportional_V_per_m\": 1234.5' '${out}/pid_file/summary.json'")
  add_test(NAME cli.bad_argument_exits_2
           COMMAND sh -c "'${cli}' simulate --no-such-option; test $? -eq 2")
  add_test(NAME cli.help_exits_0 COMMAND ${cli} simulate --help)
  # Issue 22 item 17: a misspelt subcommand is named, with the nearest one ("A subcommand is
  # required" before); a word near none lists them all; exit 2 either way.
  add_test(NAME cli.unknown_subcommand_suggests_the_nearest
           COMMAND sh -c "'${cli}' simulat --out '${out}/never' 2>'${out}.sub.err'; code=$?; cat '${out}.sub.err'; test $code -eq 2 && grep -q \"^error: unknown subcommand 'simulat'; did you mean 'simulate'?\" '${out}.sub.err' && test ! -e '${out}/never' && '${cli}' frobnicate 2>'${out}.sub.err'; code=$?; cat '${out}.sub.err'; test $code -eq 2 && grep -q \"^error: unknown subcommand 'frobnicate'; valid: simulate, check, \" '${out}.sub.err'")
  # --version prints the release and the 40-hex-digit commit of this checkout (the test reads the
  # commit with git itself; "-dirty" when tracked files are modified), and exits 0.
  add_test(NAME cli.version_prints_release_and_commit
           COMMAND sh -c "v=$('${cli}' --version) || exit 1; echo \"$v\"; c=$(git -C '${PROJECT_SOURCE_DIR}' rev-parse HEAD 2>/dev/null || echo unknown); case \"$v\" in 'hydrosteer ${PROJECT_VERSION} (commit '$c')'|'hydrosteer ${PROJECT_VERSION} (commit '$c'-dirty)') exit 0;; *) exit 1;; esac")
  # The certificate of the paper's ABSMC-DO gains on the paper's rig: Q (corrected eigenvalues)
  # and condition (30) pass, the switching-gain condition for the scenario's rho and the
  # sampled loop's 6 dB gain margin fail: exit 1. A gain set with an indefinite Q fails too. A
  # controller whose conditions cannot be checked (ABC: no certificate, no state) prints no
  # PASS and exits 4.
  add_test(NAME cli.check_gains_paper_fails_switching_and_margin
           COMMAND sh -c "'${cli}' check gains > '${out}.gains'; code=$?; cat '${out}.gains'; test $code -eq 1 && grep -q '22.8256  216.9191  520.2553' '${out}.gains' && grep -q '\\[PASS\\] Q positive definite' '${out}.gains' && grep -q '\\[FAIL\\] switching gain' '${out}.gains' && grep -q '\\[PASS\\] spectral radius' '${out}.gains' && grep -q '\\[FAIL\\] gain margin' '${out}.gains' && grep -q 'Result: FAIL' '${out}.gains'")
  add_test(NAME cli.check_gains_indefinite_fails_exit_1
           COMMAND sh -c "'${cli}' check gains --k1 1 --k2 0.01 --k3 0.1 --c1 3 --c2 0.01; test $? -eq 1")
  add_test(NAME cli.check_gains_unchecked_is_never_pass_exit_4
           COMMAND sh -c "printf '[controller]\\ntype = \"abc\"\\nstate_acquisition = \"differentiator\"\\n' | '${cli}' check gains --config - > '${out}.abc'; code=$?; cat '${out}.abc'; test $code -eq 4 && grep -q 'NOT CHECKED' '${out}.abc' && ! grep -q 'PASS' '${out}.abc'")
endif()
