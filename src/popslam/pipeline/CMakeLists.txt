# The SLAM system over a sequence and the run outputs (issue 5).
popslam_add_stage(pipeline
  SOURCES slam_system.cpp keyframe_support.cpp map_depth.cpp outputs.cpp run_sequence.cpp map_eval.cpp topdown_plot.cpp
  DEPS popslam_mapping popslam_direct popslam_segment popslam_backend popslam_popup popslam_lines popslam_io popslam_eval
       nlohmann_json::nlohmann_json spdlog::spdlog)
