popslam_add_test(test_core SOURCES test_yaml_config.cpp test_error.cpp test_error_stats.cpp DEPS popslam_core)
