popslam_add_test(test_lines SOURCES test_line_detector.cpp test_edge_selection.cpp
  DEPS popslam_lines opencv_imgcodecs)
