popslam_add_stage(popup
  SOURCES popup.cpp plane_render.cpp vanishing_points.cpp synthetic_manhattan.cpp popup_io.cpp
  DEPS popslam_core popslam_geometry popslam_io popslam_lines
       opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
