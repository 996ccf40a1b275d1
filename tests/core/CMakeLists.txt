popslam_add_test(test_core SOURCES test_yaml_config.cpp test_error.cpp DEPS popslam_core)
