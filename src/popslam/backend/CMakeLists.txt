# Plane SLAM back end: factor graph on Ceres (docs/backend.md).
popslam_add_stage(backend
  SOURCES lie_jacobians.cpp manifolds.cpp factors.cpp ground_edge_factor.cpp plane_noise.cpp plane_graph.cpp corridor_sim.cpp
  DEPS popslam_geometry popslam_core Ceres::ceres Eigen3::Eigen)
