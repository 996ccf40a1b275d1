# The SLAM frame loop in named steps (slam_system.h), the run driver and its outputs.
popslam_add_stage(pipeline
  SOURCES slam_options.cpp start_confirmation.cpp front_end.cpp motion_tracker.cpp manhattan_attitude.cpp loop_closer.cpp appearance_candidates.cpp loop_plane_merger.cpp odometry_test_noise.cpp graph_builder.cpp
          keyframe_store.cpp keyframe_samples.cpp slam_system.cpp keyframe_support.cpp map_depth.cpp outputs.cpp run_sequence.cpp topdown_plot.cpp
  DEPS popslam_mapping popslam_odometry popslam_place popslam_segment popslam_backend popslam_popup popslam_lines popslam_io
       nlohmann_json::nlohmann_json spdlog::spdlog)
