# Front end of the plane SLAM: landmarks, data association (Sec. IV-C).
set(POPSLAM_MAPPING_DEPS popslam_core popslam_geometry popslam_lines opencv_core)
if(TARGET popslam_popup)
  list(APPEND POPSLAM_MAPPING_DEPS popslam_popup)
endif()
popslam_add_stage(mapping
  SOURCES landmark_map.cpp object_top.cpp plane_association.cpp
  DEPS ${POPSLAM_MAPPING_DEPS})
