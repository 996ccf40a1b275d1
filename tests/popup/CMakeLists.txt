popslam_add_test(test_popup SOURCES test_popup.cpp test_vanishing_points.cpp DEPS popslam_popup)
