popslam_add_test(test_io
  SOURCES test_sequence.cpp test_calibration.cpp test_image_io.cpp test_convention.cpp test_video.cpp
          test_monocular_inputs.cpp test_keyframe_edges.cpp
  DEPS popslam_io)
