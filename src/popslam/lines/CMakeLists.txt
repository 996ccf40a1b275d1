popslam_add_stage(lines
  SOURCES line_segment.cpp line_detector.cpp fast_line_detector.cpp edge_selection.cpp
  DEPS popslam_core popslam_geometry opencv_core opencv_imgproc opencv_ximgproc)
