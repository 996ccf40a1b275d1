# Per-target compiler settings (no global flags, never -march=native).
function(popslam_set_options target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  # OpenCV 4.6 headers trip -Wdeprecated-enum-enum-conversion under C++20.
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-deprecated-enum-enum-conversion)
  if(POPSLAM_SANITIZE)
    # Any finding stops the program (no recovery): a test or fuzzer then fails.
    set(san -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
    target_compile_options(${target} PRIVATE ${san})
    target_link_options(${target} PUBLIC ${san})
    if(POPSLAM_FUZZ)
      target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
    endif()
  endif()
endfunction()

# popslam_add_stage(NAME SOURCES... DEPS...): one static library per pipeline
# stage, exported as popslam::popslam_<name>. Lower stages never link upper ones.
function(popslam_add_stage name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  set(target popslam_${name})
  add_library(${target} STATIC ${ARG_SOURCES})
  add_library(popslam::${target} ALIAS ${target})
  popslam_set_options(${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${ARG_DEPS})
  install(TARGETS ${target} EXPORT popslamTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

# popslam_add_test(NAME SOURCES... DEPS...): a GoogleTest executable registered
# with ctest. Tests run from the source root so ../shared resolves.
function(popslam_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  popslam_set_options(${name})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    POPSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    POPSLAM_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  include(GoogleTest)
  # Scratch files under the build tree, not the shared /tmp: the tests' fixed
  # names would collide with another checkout's tests running at the same time.
  file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/test_tmp)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "TMPDIR=${PROJECT_BINARY_DIR}/test_tmp")
endfunction()
