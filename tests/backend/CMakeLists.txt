popslam_add_test(test_backend
  SOURCES test_manifolds_factors.cpp test_plane_graph.cpp test_plane_merge.cpp test_ground_edge_factor.cpp
  DEPS popslam_backend)
