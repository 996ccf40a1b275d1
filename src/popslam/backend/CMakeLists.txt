# Plane SLAM back end: factor graph on Ceres (docs/backend.md).
set(_backend_deps popslam_geometry popslam_core Ceres::ceres Eigen3::Eigen)
# PlaneLabel comes from popup/popup_model.h, which includes OpenCV core.
if(TARGET popslam_popup)
  list(APPEND _backend_deps popslam_popup)
else()
  list(APPEND _backend_deps opencv_core)
endif()
popslam_add_stage(backend
  SOURCES lie_jacobians.cpp manifolds.cpp factors.cpp ground_edge_factor.cpp plane_noise.cpp plane_graph.cpp corridor_sim.cpp
  DEPS ${_backend_deps})
