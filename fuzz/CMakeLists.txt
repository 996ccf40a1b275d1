# libFuzzer targets, one per input parser (scripts/sanitize.sh runs each on its
# seed corpus in fuzz/corpus/<name> for a fixed time).
foreach(name trajectory calibration sequence_lists synth_files images vocabulary)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  popslam_set_options(fuzz_${name})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE popslam_io popslam_synth popslam_place)
endforeach()
