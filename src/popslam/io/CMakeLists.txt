popslam_add_stage(io
  SOURCES associate.cpp calibration.cpp image_io.cpp sequence.cpp text_table.cpp trajectory.cpp floor_alignment.cpp
          video.cpp frame_reader.cpp keyframe_edges.cpp
  DEPS popslam_geometry ${OpenCV_LIBS} yaml-cpp nlohmann_json::nlohmann_json spdlog::spdlog)
