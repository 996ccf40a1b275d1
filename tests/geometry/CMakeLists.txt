popslam_add_test(test_geometry
  SOURCES test_se3.cpp test_sim3.cpp test_plane.cpp test_camera.cpp test_jacobians.cpp test_undistort.cpp
          test_jets.cpp test_plane_label.cpp
  DEPS popslam_geometry Ceres::ceres)
