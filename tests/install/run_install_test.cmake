# cmake -P script behind the install_downstream test (tests/install/CMakeLists.txt).
# Inputs: BUILD_DIR, DOWNSTREAM_SOURCE, WORK_DIR, GENERATOR, MAKE_PROGRAM,
# CXX_COMPILER, BUILD_TYPE. Every step fails the test on a non-zero exit.
cmake_minimum_required(VERSION 3.25)
foreach(var BUILD_DIR DOWNSTREAM_SOURCE WORK_DIR GENERATOR CXX_COMPILER BUILD_TYPE)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_install_test.cmake: ${var} not set")
  endif()
endforeach()

set(prefix ${WORK_DIR}/prefix)
set(build ${WORK_DIR}/downstream-build)
# Fresh every run so a stale install or cache cannot make it pass.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

message(STATUS "install: ${BUILD_DIR} -> ${prefix}")
execute_process(
  COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} --config ${BUILD_TYPE}
  OUTPUT_FILE ${WORK_DIR}/install.log
  ERROR_VARIABLE install_err
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc}; does the build tree hold a complete build?):\n${install_err}")
endif()

set(make_arg)
if(MAKE_PROGRAM)
  set(make_arg -DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM})
endif()
message(STATUS "configure downstream project")
execute_process(
  COMMAND ${CMAKE_COMMAND} -S ${DOWNSTREAM_SOURCE} -B ${build} -G "${GENERATOR}" ${make_arg}
    -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
    -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
    -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
    -DPOPSLAM_EXPECTED_PREFIX=${prefix}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the downstream project failed (${rc})")
endif()

message(STATUS "build downstream project")
execute_process(COMMAND ${CMAKE_COMMAND} --build ${build} --config ${BUILD_TYPE} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the downstream project failed (${rc})")
endif()

find_program(exe popslam_downstream PATHS ${build} ${build}/${BUILD_TYPE} NO_DEFAULT_PATH REQUIRED)
execute_process(COMMAND ${exe} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "popslam_downstream exited with ${rc}")
endif()
if(NOT out MATCHES "popslam downstream OK")
  message(FATAL_ERROR "popslam_downstream did not report success")
endif()
