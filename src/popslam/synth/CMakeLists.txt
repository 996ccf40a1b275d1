popslam_add_stage(synth
  SOURCES scene.cpp walk.cpp renderer.cpp synth_sequence.cpp random_scene.cpp segmentation_samples.cpp
  DEPS popslam_io popslam_geometry popslam_core Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs yaml-cpp
       nlohmann_json::nlohmann_json)
