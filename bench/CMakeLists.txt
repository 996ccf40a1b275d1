# Benchmarks (Google Benchmark). Speed is measured here, never asserted in tests.
file(GLOB POPSLAM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS POPSLAM_BENCH_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  popslam_set_options(${name})
  target_link_libraries(${name} PRIVATE popslam::popslam benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE POPSLAM_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
endforeach()
