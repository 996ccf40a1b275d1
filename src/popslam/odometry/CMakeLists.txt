# Visual odometry between keyframes: ORB feature matching, PnP RANSAC on the
# previous keyframe's pop-up depth (P3P samples), photometric alignment and
# the semi-dense keyframe depth and direct odometry of the paper's Sec. V-A.
popslam_add_stage(odometry
  SOURCES feature_odometry.cpp feature_matching.cpp p3p.cpp pnp_ransac.cpp photometric_alignment.cpp keyframe_depth.cpp
          direct_odometry.cpp two_view_rotation.cpp
  DEPS popslam_core popslam_geometry opencv_core opencv_imgproc opencv_features2d opencv_calib3d)
# The matcher's kernels must agree to the bit: no fused multiply-add in the
# radius test of the AVX-512 kernel (GCC contracts by default in gnu++ mode).
set_source_files_properties(feature_matching.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
