# libFuzzer targets (clang only): `make fuzz FUZZ_SECONDS=N` builds them in the ASan+UBSan tree
# that `make test-asan` uses (build-asan, -DHYDROSTEER_FUZZ=ON), where the library is instrumented
# (ASan, UBSan and fuzzer-no-link's coverage, which leaves out what coverage_ignorelist.txt.in
# lists) and each target links -fsanitize=fuzzer. Seed corpora: the shipped files (scenarios/,
# tests/io/data/, fuzz/seeds/); see docs/cli.md, "Fuzzing".
function(hydrosteer_add_fuzz_target name source)
  add_executable(${name} ${source})
  # The inputs are io's and analysis's (hydrosteer::io brings analysis, rt's config types and
  # the layers below), so the fuzz build compiles neither the HIL link nor the DAQ backend.
  target_link_libraries(${name} PRIVATE hydrosteer::io nlohmann_json::nlohmann_json
                        hydrosteer_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined
                         -fno-sanitize-recover=undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_compile_definitions(${name} PRIVATE
    HYDROSTEER_FUZZ_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/io/data")
endfunction()

hydrosteer_add_fuzz_target(fuzz_scenario_toml scenario_toml_fuzz.cpp)
hydrosteer_add_fuzz_target(fuzz_csv csv_fuzz.cpp)
hydrosteer_add_fuzz_target(fuzz_gains_json gains_json_fuzz.cpp)

# coverage_ignorelist.txt.in leaves out identify, campaign and app by file, which is safe only
# while no fuzz target links them: an inline function compiled both there and in a linked
# component could otherwise reach a target as the uninstrumented copy. This fails when one does,
# and when nm cannot list the target (the symbols go to a file first: in a pipe, nm's failure
# would be lost and an empty listing would pass).
if(HYDROSTEER_BUILD_TESTS)
  foreach(target IN ITEMS fuzz_scenario_toml fuzz_csv fuzz_gains_json)
    set(symbols ${CMAKE_CURRENT_BINARY_DIR}/${target}.symbols)
    add_test(NAME fuzz.${target}_links_none_of_the_code_left_without_coverage
             COMMAND sh -c "'${CMAKE_NM}' -C '$<TARGET_FILE:${target}>' > '${symbols}' && grep -q 'LLVMFuzzerTestOneInput' '${symbols}' && ! grep -E 'hydrosteer::(identify|campaign|app)::' '${symbols}'")
  endforeach()
endif()
