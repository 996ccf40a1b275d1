popslam_add_stage(popup
  SOURCES popup.cpp plane_render.cpp vanishing_points.cpp synthetic_manhattan.cpp
  DEPS popslam_core popslam_geometry popslam_lines opencv_core opencv_imgproc spdlog::spdlog)
