# `hydrosteer campaign report` end to end (docs/campaigns.md, docs/cli.md) on synthetic campaign
# databases with known properties, written by make_campaign.py (the fixture, run once):
# check_report.py reads each report.md back and recomputes every number from the database.
if(TARGET hydrosteer_cli)
  set(cli $<TARGET_FILE:hydrosteer_cli>)
  set(py /usr/bin/python3)
  set(src ${CMAKE_CURRENT_SOURCE_DIR})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/campaign_report_out)
  add_test(NAME cli.campaign_report_fixture_synthetic_databases
           COMMAND sh -c "rm -rf '${out}' && for kind in three one empty; do ${py} '${src}/make_campaign.py' '${out}/'$kind $kind || exit 1; done && mkdir -p '${out}/corrupt' && head -c 4096 /dev/urandom > '${out}/corrupt/campaign.sqlite' && mkdir -p '${out}/missing'")
  set_tests_properties(cli.campaign_report_fixture_synthetic_databases PROPERTIES
                       FIXTURES_SETUP campaign_databases)

  # Three controllers, no threshold: the failures are the runs that did not complete, so the
  # Wilson intervals are known: absmc-do 5 of 100 -> (0.02155, 0.1118) (hand-computed from
  # the formula in docs/campaigns.md), abc 1 of 100 -> (0.001767, 0.05449), pid 0 of 100 ->
  # (0, 0.03699). The RMSE depends on the mass only, the peak error on the bandwidth grid
  # only: each must rank first in its tornado, and the bandwidth stay below the noise level
  # for the RMSE.
  add_test(NAME cli.campaign_report_three_controllers_numbers_match_the_database
           COMMAND sh -c "d='${out}/three' && rm -f \"$d/report.md\" && '${cli}' campaign report \"$d\" && ${py} '${src}/check_report.py' \"$d/report.md\" \"$d/campaign.sqlite\" --replay-dir \"$d\" --expect-wilson absmc-do=0.02155,0.1118 --expect-wilson abc=0.001767,0.05449 --expect-wilson pid=0,0.03699 --expect-first absmc-do:after_transient_rmse_m=plant.load.mass_kg --expect-first pid:after_transient_rmse_m=plant.load.mass_kg --expect-first abc:after_transient_peak_abs_error_m=valve.bandwidth_hz --expect-below-noise pid:after_transient_rmse_m=valve.bandwidth_hz --expect-below-noise absmc-do:after_transient_rmse_m=valve.bandwidth_hz")
  # A threshold adds the completed runs over it to the failures (and to the worst runs first);
  # --out elsewhere puts the figures next to it under its stem; --svg adds the SVGs.
  add_test(NAME cli.campaign_report_threshold_out_and_svg
           COMMAND sh -c "d='${out}/three' && o='${out}/elsewhere' && rm -rf \"$o\" && mkdir -p \"$o\" && '${cli}' campaign report \"$d\" --out \"$o/robust.md\" --threshold after_transient_rmse_m=0.004 --worst 5 --svg && ${py} '${src}/check_report.py' \"$o/robust.md\" \"$d/campaign.sqlite\" --threshold after_transient_rmse_m=0.004 --worst 5 --replay-dir \"$d\" && grep -q '| 5 | 26 | 31 | 0.31 |' \"$o/robust.md\" && test -s \"$o/robust_ecdf.svg\" && test -s \"$o/robust_failures.svg\" && test -s \"$o/robust_sensitivity.svg\"")
  add_test(NAME cli.campaign_report_one_controller
           COMMAND sh -c "d='${out}/one' && '${cli}' campaign report \"$d\" --worst 3 && ${py} '${src}/check_report.py' \"$d/report.md\" \"$d/campaign.sqlite\" --worst 3 --replay-dir \"$d\" --expect-first pid:after_transient_rmse_m=plant.load.mass_kg --expect-wilson pid=0,0.06017")
  # A campaign still running: committed runs (still in the WAL) are read, the transaction in
  # flight is not, and the writer is not blocked.
  add_test(NAME cli.campaign_report_reads_a_running_campaign_as_committed
           COMMAND ${py} ${src}/report_while_running.py ${cli} ${out}/running)

  # Refusals: exit 2, a message saying why, nothing written (and an earlier report kept).
  add_test(NAME cli.campaign_report_no_runs_exits_2_and_writes_nothing
           COMMAND sh -c "d='${out}/empty' && '${cli}' campaign report \"$d\" 2> \"$d.err\"; code=$?; cat \"$d.err\"; test $code -eq 2 && grep -q 'no runs stored yet' \"$d.err\" && test -z \"$(ls \"$d\" | grep -v '^campaign.sqlite')\"")
  add_test(NAME cli.campaign_report_corrupt_database_exits_2_and_writes_nothing
           COMMAND sh -c "d='${out}/corrupt' && '${cli}' campaign report \"$d\" 2> \"$d.err\"; code=$?; cat \"$d.err\"; test $code -eq 2 && grep -q 'campaign.sqlite: cannot' \"$d.err\" && test \"$(ls \"$d\")\" = campaign.sqlite")
  add_test(NAME cli.campaign_report_missing_database_exits_2
           COMMAND sh -c "d='${out}/missing' && '${cli}' campaign report \"$d\" 2> \"$d.err\"; code=$?; cat \"$d.err\"; test $code -eq 2 && grep -q 'has no campaign.sqlite' \"$d.err\" && test -z \"$(ls \"$d\")\"")
  add_test(NAME cli.campaign_report_bad_threshold_exits_2_and_keeps_the_earlier_report
           COMMAND sh -c "d='${out}/one' && o='${out}/bad_threshold' && rm -rf \"$o\" && mkdir -p \"$o\" && '${cli}' campaign report \"$d\" --out \"$o/r.md\" > /dev/null && cp \"$o/r.md\" \"$o/before\" && '${cli}' campaign report \"$d\" --out \"$o/r.md\" --threshold rmse=1 2> \"$o/err1\"; c1=$?; '${cli}' campaign report \"$d\" --out \"$o/r.md\" --threshold after_transient_rmse_m=abc 2> \"$o/err2\"; c2=$?; cat \"$o/err1\" \"$o/err2\"; test $c1 -eq 2 && test $c2 -eq 2 && grep -q \"unknown metric 'rmse' (valid: whole_run_samples, whole_run_peak_abs_error_m\" \"$o/err1\" && grep -q 'is not a finite number' \"$o/err2\" && cmp \"$o/r.md\" \"$o/before\" && test -z \"$(ls \"$o\" | grep partial)\"")
  set_tests_properties(cli.campaign_report_three_controllers_numbers_match_the_database
                       cli.campaign_report_threshold_out_and_svg
                       cli.campaign_report_one_controller
                       cli.campaign_report_no_runs_exits_2_and_writes_nothing
                       cli.campaign_report_corrupt_database_exits_2_and_writes_nothing
                       cli.campaign_report_missing_database_exits_2
                       cli.campaign_report_bad_threshold_exits_2_and_keeps_the_earlier_report
                       PROPERTIES FIXTURES_REQUIRED campaign_databases)
endif()

# Issue 22 item 12: every ECDF panel, log-scale ones included, has labelled x ticks.
add_test(NAME campaign_report.ecdf_log_axes_have_labelled_ticks
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_ecdf_log_axes.py
                 ${PROJECT_SOURCE_DIR}/python)
set_tests_properties(campaign_report.ecdf_log_axes_have_labelled_ticks PROPERTIES
                     ENVIRONMENT "MPLBACKEND=Agg")
