popslam_add_stage(popup
  SOURCES popup.cpp plane_render.cpp
  DEPS popslam_core popslam_geometry popslam_lines opencv_core opencv_imgproc spdlog::spdlog)
