# A minimal downstream consumer of an installed popslam (see ../CMakeLists.txt).
cmake_minimum_required(VERSION 3.25)
project(popslam_downstream LANGUAGES CXX)

find_package(popslam REQUIRED)
# Must be the freshly installed package, not a build tree or another install.
if(POPSLAM_EXPECTED_PREFIX)
  file(REAL_PATH "${popslam_DIR}" found)
  file(REAL_PATH "${POPSLAM_EXPECTED_PREFIX}" expected)
  string(FIND "${found}" "${expected}/" pos)
  if(NOT pos EQUAL 0)
    message(FATAL_ERROR "found popslam in ${found}, expected under ${expected}")
  endif()
endif()

add_executable(popslam_downstream main.cpp)
target_link_libraries(popslam_downstream PRIVATE popslam::popslam)
