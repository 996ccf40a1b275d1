# A glob because helper "eval" adds trajectory.cpp in this folder.
file(GLOB POPSLAM_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
popslam_add_stage(io SOURCES ${POPSLAM_IO_SOURCES} DEPS popslam_geometry ${OpenCV_LIBS} yaml-cpp spdlog::spdlog)
