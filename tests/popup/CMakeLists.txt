popslam_add_test(test_popup SOURCES test_popup.cpp DEPS popslam_popup)
