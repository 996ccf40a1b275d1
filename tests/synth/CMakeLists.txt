popslam_add_test(test_synth SOURCES test_scene.cpp test_render.cpp DEPS popslam_synth nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc)
