# The popslam CLI: argument parsing only; every command calls into the library.
file(GLOB POPSLAM_CMD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(popslam_cli main.cpp ${POPSLAM_CMD_SOURCES})
set_target_properties(popslam_cli PROPERTIES OUTPUT_NAME popslam)
popslam_set_options(popslam_cli)
target_link_libraries(popslam_cli PRIVATE popslam::popslam CLI11::CLI11)
install(TARGETS popslam_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
