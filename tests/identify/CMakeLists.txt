# System identification (docs/identification.md): rig A's logs (tests/identify/data, a copy of
# ../shared/rigdata so that a clean clone tests it), bad logs and rig files, the [identify]
# table, hydrosteer's own plant where the truth is known.
hydrosteer_add_test_suite(identify_tests rig_a_test.cpp bad_log_test.cpp long_log_test.cpp
  own_plant_test.cpp)
target_include_directories(identify_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/io)  # io_test_support
target_compile_definitions(identify_tests PRIVATE
  HYDROSTEER_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")
target_compile_definitions(identify_tests PRIVATE
  HYDROSTEER_RIG_A_IDENTIFIED_DIR="${HYDROSTEER_RIG_A_IDENTIFIED_DIR}")
# The longest test under ASan+UBSan (490 s) and the fixture freqresp.cli_rig_identified reads.
hydrosteer_discovered_test_properties(RigA.IdentifiedOnTrainReproducesValidWithinTheNoiseCaps
  COST 490 FIXTURES_SETUP rig_a_identified)
