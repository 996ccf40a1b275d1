popslam_add_test(test_io
  SOURCES test_sequence.cpp test_calibration.cpp test_image_io.cpp test_convention.cpp
  DEPS popslam_io)
# eval/gt_planes.cpp is owned by io; eval's CMakeLists globs it into popslam_eval.
if(TARGET popslam_eval)
  popslam_add_test(test_gt_planes SOURCES test_gt_planes.cpp DEPS popslam_eval)
endif()
