# Visual odometry between keyframes (feature PnP on pop-up depth; the
# LSD-style semi-dense direct odometry of the paper's Sec. V goes here too).
popslam_add_stage(direct
  SOURCES feature_odometry.cpp pnp_ransac.cpp photometric_alignment.cpp
  DEPS popslam_core popslam_geometry opencv_core opencv_imgproc opencv_features2d opencv_calib3d)
