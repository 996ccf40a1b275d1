popslam_add_stage(geometry
  SOURCES camera.cpp undistort.cpp
  DEPS popslam_core Eigen3::Eigen opencv_core opencv_imgproc opencv_calib3d)
