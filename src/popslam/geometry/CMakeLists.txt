popslam_add_stage(geometry
  SOURCES camera.cpp undistort.cpp plane_label.cpp pixel_rays.cpp plane_ransac.cpp
  DEPS popslam_core Eigen3::Eigen opencv_core opencv_imgproc opencv_calib3d)
