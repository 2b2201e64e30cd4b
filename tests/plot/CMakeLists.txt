# `hydrosteer plot` and `hydrosteer compare` end to end (docs/cli.md): two 1 s runs of
# `simulate` (the fixture, run once), then the figures and the table drawn from them. The PID
# run writes trace.csv too (--trace all; a CLI without --trace refuses it and writes both by
# default, hence the fallback) for the CSV reader's test.
if(TARGET hydrosteer_cli)
  set(cli $<TARGET_FILE:hydrosteer_cli>)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/plot_out)
  set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)
  add_test(NAME cli.plot_fixture_two_short_runs
           COMMAND sh -c "rm -rf '${out}' && '${cli}' simulate --config '${data}/absmc_1s.toml' --out '${out}/absmc' > /dev/null && { '${cli}' simulate --trace all --config '${data}/pid_1s.toml' --out '${out}/pid' > /dev/null 2>&1 || '${cli}' simulate --config '${data}/pid_1s.toml' --out '${out}/pid' > /dev/null; } && test -s '${out}/pid/trace.csv'")
  set_tests_properties(cli.plot_fixture_two_short_runs PROPERTIES FIXTURES_SETUP plot_runs)

  # plot: PNG and SVG in DIR, the title from summary.json (the SVG keeps its text).
  add_test(NAME cli.plot_writes_png_and_svg
           COMMAND sh -c "rm -f '${out}/absmc/plot.png' '${out}/absmc/plot.svg' && '${cli}' plot '${out}/absmc' && head -c 8 '${out}/absmc/plot.png' | od -An -c | grep -q 'P   N   G' && grep -q 'nominal, controller absmc-do' '${out}/absmc/plot.svg' && test ! -e '${out}/absmc/plot.png.partial'")
  # trace.csv with '#' comment lines and no trace.mat: read the same way.
  add_test(NAME cli.plot_reads_csv_with_comment_lines
           COMMAND sh -c "rm -rf '${out}/csv_only' && mkdir -p '${out}/csv_only' && cp '${out}/pid/summary.json' '${out}/csv_only/' && { printf '# hydrosteer test\\n# a second comment line\\n'; cat '${out}/pid/trace.csv'; } > '${out}/csv_only/trace.csv' && '${cli}' plot '${out}/csv_only' && test -s '${out}/csv_only/plot.png' && test -s '${out}/csv_only/plot.svg'")
  # No trace (a --trace none run): exit 2, a message naming the directory, nothing written.
  add_test(NAME cli.plot_without_trace_exits_2_and_writes_nothing
           COMMAND sh -c "rm -rf '${out}/no_trace' && mkdir -p '${out}/no_trace' && cp '${out}/pid/summary.json' '${out}/no_trace/' && '${cli}' plot '${out}/no_trace' 2> '${out}/no_trace.err'; code=$?; cat '${out}/no_trace.err'; test $code -eq 2 && grep -q 'no_trace has no trace.mat or trace.csv' '${out}/no_trace.err' && test ! -e '${out}/no_trace/plot.png'")
  # Issue 22 item 15: a trace another run wrote (ABSMC-DO's trace.mat beside a PID run's
  # summary.json) is refused by plot and compare, naming the key that differs; and simulate
  # into a directory with fewer trace files than the run before removes the earlier traces.
  add_test(NAME cli.plot_and_compare_refuse_a_trace_of_another_run
           COMMAND sh -c "s='${out}/stale' && rm -rf \"$s\" && mkdir -p \"$s\" && '${cli}' simulate --config '${data}/pid_1s.toml' --trace none --out \"$s/d\" > /dev/null && cp '${out}/absmc/trace.mat' \"$s/d/\" && '${cli}' plot \"$s/d\" 2> \"$s/plot.err\"; code=$?; cat \"$s/plot.err\"; test $code -eq 2 && grep -q 'trace.mat was written by another run than' \"$s/plot.err\" && grep -q \"controller.type is 'absmc-do' in the trace and 'pid' in summary.json\" \"$s/plot.err\" && test ! -e \"$s/d/plot.png\" && '${cli}' compare --out \"$s/c.png\" '${out}/absmc' \"$s/d\" > /dev/null 2> \"$s/compare.err\"; code=$?; cat \"$s/compare.err\"; test $code -eq 2 && grep -q 'was written by another run' \"$s/compare.err\" && test ! -e \"$s/c.png\" && '${cli}' simulate --config '${data}/absmc_1s.toml' --trace all --out \"$s/w\" > /dev/null && '${cli}' simulate --config '${data}/pid_1s.toml' --trace csv --out \"$s/w\" > /dev/null && test ! -e \"$s/w/trace.mat\" && '${cli}' plot \"$s/w\" && '${cli}' simulate --config '${data}/absmc_1s.toml' --trace none --out \"$s/w\" > /dev/null && test ! -e \"$s/w/trace.csv\" && test -s \"$s/w/summary.json\"")
  set_tests_properties(cli.plot_writes_png_and_svg cli.plot_reads_csv_with_comment_lines
                       cli.plot_without_trace_exits_2_and_writes_nothing
                       cli.plot_and_compare_refuse_a_trace_of_another_run
                       PROPERTIES FIXTURES_REQUIRED plot_runs)

  # compare: one row per directory holding summary.json's metrics, and the overlay figure.
  add_test(NAME cli.compare_table_has_the_summary_metrics
           COMMAND sh -c "rm -f '${out}/compare.png' && '${cli}' compare --out '${out}/compare.png' '${out}/absmc' '${out}/pid' > '${out}/compare.txt' && cat '${out}/compare.txt' && /usr/bin/python3 '${CMAKE_CURRENT_SOURCE_DIR}/check_compare_table.py' '${out}/compare.txt' '${out}/absmc' '${out}/pid' && head -c 8 '${out}/compare.png' | od -An -c | grep -q 'P   N   G'")
  add_test(NAME cli.compare_without_summary_exits_2
           COMMAND sh -c "rm -rf '${out}/empty' && mkdir -p '${out}/empty' && '${cli}' compare --out '${out}/empty.png' '${out}/absmc' '${out}/empty' 2> '${out}/empty.err'; code=$?; cat '${out}/empty.err'; test $code -eq 2 && grep -q 'empty has no summary.json' '${out}/empty.err' && test ! -e '${out}/empty.png'")
  set_tests_properties(cli.compare_table_has_the_summary_metrics cli.compare_without_summary_exits_2
                       PROPERTIES FIXTURES_REQUIRED plot_runs)
endif()
