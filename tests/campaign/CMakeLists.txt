# Campaigns (docs/campaigns.md): sampling plans, the campaign file, the store, the runner and
# the threaded engine (campaign_tests), and, through
# the built binary, kill -9 and resume, thread and rank invariance, replay and robust tuning.
hydrosteer_add_test_suite(campaign_tests campaign_engine_test.cpp sampling_test.cpp
                          campaign_config_test.cpp campaign_store_test.cpp)
target_compile_definitions(campaign_tests PRIVATE
  HYDROSTEER_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")
target_include_directories(campaign_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/io)  # io_test_support

# campaign_store_test.cpp reads the database with SQLite's own API, and kills (SIGKILL) and
# starves (RLIMIT_FSIZE) a writer process that stores synthetic runs.
add_executable(campaign_store_writer campaign_store_writer.cpp)
target_link_libraries(campaign_store_writer PRIVATE hydrosteer::campaign hydrosteer_warnings
                                                    hydrosteer_sanitizers)
target_link_libraries(campaign_tests PRIVATE SQLite::SQLite3)
add_dependencies(campaign_tests campaign_store_writer)
target_compile_definitions(campaign_tests PRIVATE
  HYDROSTEER_CAMPAIGN_STORE_WRITER="$<TARGET_FILE:campaign_store_writer>")

if(TARGET hydrosteer_cli)
  set(cli $<TARGET_FILE:hydrosteer_cli>)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/cli_out)
  set(here ${CMAKE_CURRENT_SOURCE_DIR})
  file(MAKE_DIRECTORY ${out})
  # kill -9 at seeded random moments, resume until complete: every run once, each identical to
  # an uninterrupted campaign's.
  add_test(NAME campaign.kill_9_and_resume
           COMMAND sh ${here}/kill_and_resume.sh ${cli} ${here}/data/kill.toml ${out}/kill 7)
  set_tests_properties(campaign.kill_9_and_resume PROPERTIES TIMEOUT 300)
  # SIGINT stops after the batch in flight (exit 130, "interrupted"); --resume (the stored config,
  # no --config) completes it, identical to an uninterrupted campaign.
  add_test(NAME campaign.sigint_stops_and_resume_completes
           COMMAND sh -c "rm -rf '${out}/sigint' && mkdir -p '${out}/sigint' && { '${cli}' campaign --config '${here}/data/kill.toml' --runs 1000 --batch 16 --out '${out}/sigint/a' 2>'${out}/sigint/err' & pid=$!; n=0; until grep -q 'runs stored' '${out}/sigint/err' || [ $n -ge 600 ]; do sleep 0.05; n=$((n+1)); done; kill -INT $pid; wait $pid; code=$?; }; cat '${out}/sigint/err'; test $code -eq 130 && grep -q '^interrupted: ' '${out}/sigint/err' && '${cli}' campaign --resume --out '${out}/sigint/a' --quiet && '${cli}' campaign --config '${here}/data/kill.toml' --runs 1000 --out '${out}/sigint/b' --quiet && /usr/bin/python3 '${here}/compare_databases.py' '${out}/sigint/a/campaign.sqlite' '${out}/sigint/b/campaign.sqlite' --expect-runs 2000")
  # replay writes the run's trace and checks its metrics against the database bit for bit.
  add_test(NAME campaign.replay_is_bit_identical
           COMMAND sh -c "rm -rf '${out}/replay' && '${cli}' campaign --config '${here}/data/invariance.toml' --out '${out}/replay/c' --quiet && '${cli}' campaign replay '${out}/replay/c' --run 13 --out '${out}/replay/r13' --trace csv > '${out}/replay.txt' && cat '${out}/replay.txt' && grep -q 'bit-identical to the stored run' '${out}/replay.txt' && test -s '${out}/replay/r13/trace.csv' && test -s '${out}/replay/r13/summary.json'")
  # Issue 22 item 10: a database a killed writer left with a hot journal (make_hot_journal.py)
  # is replayed, reported and resumed (without --config: the read-only open of the stored
  # config); each was "attempt to write a readonly database" (exit 2) before.
  add_test(NAME campaign.hot_journal_resumes_reports_and_replays
           COMMAND sh -c "h='${out}/hot' && rm -rf \"$h\" && '${cli}' campaign --config '${here}/data/invariance.toml' --out \"$h/a\" --quiet && for d in b c d; do /usr/bin/python3 '${here}/make_hot_journal.py' \"$h/a/campaign.sqlite\" \"$h/$d/campaign.sqlite\" || exit 1; test -s \"$h/$d/campaign.sqlite-journal\" || exit 1; done && '${cli}' campaign replay \"$h/b\" --run 13 --out \"$h/r13\" --trace none && '${cli}' campaign report \"$h/c\" && test -s \"$h/c/report.md\" && '${cli}' campaign --resume --out \"$h/d\" --quiet && test ! -e \"$h/d/campaign.sqlite-journal\" && /usr/bin/python3 '${here}/compare_databases.py' \"$h/a/campaign.sqlite\" \"$h/d/campaign.sqlite\" --expect-runs 24")
  # Issue 22 item 12: a run index or count that is not a whole number is named as written
  # (replay --run -1 reported run 18446744073709551615; --runs abc said "not in range").
  add_test(NAME campaign.run_indices_and_counts_must_be_whole_numbers
           COMMAND sh -c "n='${out}/numbers' && rm -rf \"$n\" && mkdir -p \"$n\" && '${cli}' campaign replay \"$n\" --run -1 --out \"$n/r\" 2> \"$n/run.err\"; code=$?; cat \"$n/run.err\"; test $code -eq 2 && grep -q \"'-1' is not a whole number; valid: 0 to \" \"$n/run.err\" && ! grep -q 'run 18446744073709551615' \"$n/run.err\" && '${cli}' campaign --config '${here}/data/invariance.toml' --runs abc --out \"$n/c\" 2> \"$n/runs.err\"; code=$?; cat \"$n/runs.err\"; test $code -eq 2 && grep -q \"'abc' is not a whole number; valid: 1 to 100000000\" \"$n/runs.err\" && test ! -e \"$n/c\"")
  # Issue 22 item 12: --statistic is robust tuning's; without --campaign it was ignored.
  add_test(NAME campaign.tune_statistic_without_campaign_is_refused
           COMMAND sh -c "t='${out}/tune_statistic' && rm -rf \"$t\" && '${cli}' tune --statistic max --evaluations 2 --duration 0.5 --quiet --out \"$t/gains.json\" 2> \"$t.err\"; code=$?; cat \"$t.err\"; test $code -eq 2 && grep -q \"'max' applies to robust tuning over a campaign's samples: add --campaign FILE\" \"$t.err\" && test ! -e \"$t\"")
  # Issue 22 item 12: the start cost is the starting gains clamped into the search box, and
  # tune says so (the paper PID's K_d = 0 lies below the box).
  add_test(NAME campaign.tune_says_when_the_start_is_clamped
           COMMAND sh -c "t='${out}/tune_clamped' && rm -rf \"$t\" && '${cli}' tune --evaluations 4 --duration 0.5 --threads 2 --quiet --out \"$t/gains.json\" > \"$t.txt\" && cat \"$t.txt\" && grep -q '^          start = the starting gains clamped into the search box: derivative_V_s_per_m 0 -> 0.001$' \"$t.txt\" && test $(grep -c 'clamped into the search box' \"$t.txt\") -eq 1")
  # An existing campaign is never overwritten: a second run into it exits 2 and keeps every row.
  add_test(NAME campaign.existing_database_is_not_overwritten
           COMMAND sh -c "rm -rf '${out}/again' && '${cli}' campaign --config '${here}/data/invariance.toml' --out '${out}/again' --quiet && cp '${out}/again/campaign.sqlite' '${out}/again.before' && '${cli}' campaign --config '${here}/data/invariance.toml' --out '${out}/again' --quiet 2>'${out}/again.err'; code=$?; cat '${out}/again.err'; test $code -eq 2 && grep -q -- '--resume' '${out}/again.err' && /usr/bin/python3 '${here}/compare_databases.py' '${out}/again.before' '${out}/again/campaign.sqlite' --expect-runs 24")
  # tune --campaign writes a gains file that lowers the statistic it was asked for.
  add_test(NAME campaign.tune_over_a_campaign
           COMMAND sh -c "rm -rf '${out}/tune' && '${cli}' tune --campaign '${here}/data/tune.toml' --evaluations 8 --statistic p95 --out '${out}/tune/gains.json' --quiet > '${out}/tune.txt' && cat '${out}/tune.txt' && grep -q '^PID       start p95 cost ' '${out}/tune.txt' && grep -q '\"type\": \"pid\"' '${out}/tune/gains.json'")
  if(HYDROSTEER_HAVE_MPI)
    add_test(NAME campaign.thread_and_rank_invariance
             COMMAND sh ${here}/mpi_invariance.sh ${cli} ${here}/data/invariance.toml ${out}/ranks)
    set_tests_properties(campaign.thread_and_rank_invariance PROPERTIES TIMEOUT 600)
    if(HYDROSTEER_SANITIZE)
      # Open MPI does not free what MPI_Init allocates before exit, which LeakSanitizer would
      # report for every rank; leaks of hydrosteer's own campaign code are checked by the other
      # campaign tests, which run the same engine code paths without MPI.
      set_tests_properties(campaign.thread_and_rank_invariance PROPERTIES ENVIRONMENT
                           "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
    endif()
  endif()
endif()
