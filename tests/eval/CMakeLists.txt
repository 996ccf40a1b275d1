popslam_add_test(test_eval SOURCES test_trajectory_io.cpp test_ate_rpe.cpp DEPS popslam_eval)
