# Front end of the plane SLAM: landmarks, data association (Sec. IV-C).
popslam_add_stage(mapping
  SOURCES landmark_map.cpp object_top.cpp plane_association.cpp
  DEPS popslam_core popslam_geometry)
