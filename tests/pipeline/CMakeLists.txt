popslam_add_test(test_pipeline SOURCES test_slam_system.cpp test_slam_parts.cpp test_start_confirmation.cpp test_run_sequence.cpp
  test_option_ranges.cpp
  DEPS popslam_pipeline popslam_synth popslam_eval)
