cmake_minimum_required(VERSION 3.25)
project(popslam VERSION 0.1.0 LANGUAGES CXX)

# Release by default: SLAM in Debug is too slow to be useful.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(POPSLAM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(POPSLAM_BUILD_BENCH "Build the Google Benchmark programs" ON)
# scripts/sanitize.sh: AddressSanitizer + UndefinedBehaviorSanitizer on every
# target, and (clang only) the libFuzzer targets of fuzz/.
option(POPSLAM_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(POPSLAM_FUZZ "Build the libFuzzer targets in fuzz/ (clang; implies POPSLAM_SANITIZE)" OFF)
if(POPSLAM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "POPSLAM_FUZZ needs clang (libFuzzer): CXX=clang++")
  endif()
  set(POPSLAM_SANITIZE ON)
endif()

set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)
include(cmake/CompilerOptions.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d features2d ximgproc dnn)
find_package(Ceres 2.1 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

add_subdirectory(src/popslam)
add_subdirectory(apps)

if(POPSLAM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(POPSLAM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(POPSLAM_FUZZ)
  add_subdirectory(fuzz)
endif()

# ---- install + CMake package so that find_package(popslam) works downstream
include(CMakePackageConfigHelpers)
install(DIRECTORY src/popslam DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h")
# Shipped networks and the place vocabulary (models/README.md), where
# shipped_model.h looks for them.
if(EXISTS ${PROJECT_SOURCE_DIR}/models)
  install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/popslam/models FILES_MATCHING PATTERN "*.onnx" PATTERN "*.bin")
endif()
install(EXPORT popslamTargets NAMESPACE popslam::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/popslam)
configure_package_config_file(cmake/popslamConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/popslamConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/popslam)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/popslamConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/popslamConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/popslamConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/popslam)
