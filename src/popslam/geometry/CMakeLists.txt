popslam_add_stage(geometry
  SOURCES camera.cpp
  DEPS popslam_core Eigen3::Eigen)
