popslam_add_test(test_geometry SOURCES test_se3.cpp DEPS popslam_geometry)
