# A glob because helpers "io" (gt_planes.cpp) and "popup" (depth_metrics.cpp) add files here.
file(GLOB POPSLAM_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
popslam_add_stage(eval SOURCES ${POPSLAM_EVAL_SOURCES} DEPS popslam_io nlohmann_json::nlohmann_json)
