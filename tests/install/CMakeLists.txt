# Install test: `cmake --install` this build tree into a scratch prefix, then
# configure, build and run a downstream project that uses
# find_package(popslam) + popslam::popslam (tests/install/downstream/).
# Needs a complete build (as after scripts/setup.sh); skip with `ctest -LE install`.
set(POPSLAM_INSTALL_TEST_DIR ${CMAKE_BINARY_DIR}/install-test)
if(CMAKE_CONFIGURATION_TYPES)
  set(popslam_install_test_config $<CONFIG>)
elseif(CMAKE_BUILD_TYPE)
  set(popslam_install_test_config ${CMAKE_BUILD_TYPE})
else()
  set(popslam_install_test_config Release)
endif()
add_test(NAME install_downstream
  COMMAND ${CMAKE_COMMAND}
    "-DBUILD_DIR=${CMAKE_BINARY_DIR}"
    "-DDOWNSTREAM_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/downstream"
    "-DWORK_DIR=${POPSLAM_INSTALL_TEST_DIR}"
    "-DGENERATOR=${CMAKE_GENERATOR}"
    "-DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
    "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
    "-DBUILD_TYPE=${popslam_install_test_config}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_install_test.cmake)
set_tests_properties(install_downstream PROPERTIES
  LABELS install
  TIMEOUT 600
  # Another install_downstream run would share the scratch dir.
  RESOURCE_LOCK popslam_install_test_dir)
