# End-to-end tests of the real popslam binary (built first).
popslam_add_test(test_cli SOURCES test_cli_eval.cpp test_cli_segment.cpp test_cli_popup.cpp test_cli_run.cpp
  test_cli_checks.cpp test_cli_synth_segment.cpp test_cli_start.cpp test_cli_vocabulary.cpp test_cli_report.cpp
  DEPS popslam_eval popslam_segment popslam_place nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE POPSLAM_CLI="$<TARGET_FILE:popslam_cli>"
  POPSLAM_FIXTURE_DIR="${PROJECT_SOURCE_DIR}/tests/data")
add_dependencies(test_cli popslam_cli)

# Hostile inputs against the real binary (scripts/probe_sweep.sh): every refusal
# names what was wrong, skips warn, nothing crashes, hangs or writes NaN.
add_test(NAME ProbeSweep.HostileInputsAreRefusedOrSkippedByName
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/probe_sweep.sh $<TARGET_FILE:popslam_cli> ${CMAKE_CURRENT_BINARY_DIR}/probe_sweep)
set_tests_properties(ProbeSweep.HostileInputsAreRefusedOrSkippedByName PROPERTIES TIMEOUT 900)
