popslam_add_test(test_io
  SOURCES test_sequence.cpp test_calibration.cpp test_image_io.cpp test_convention.cpp
  DEPS popslam_io)
