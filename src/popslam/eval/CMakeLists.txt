# Evaluation against ground truth, above the algorithms it measures:
# trajectories (ATE, RPE), depth and planes of the pop-up, the ground
# segmentation and the SLAM map.
popslam_add_stage(eval
  SOURCES alignment.cpp trajectory_match.cpp ate.cpp rpe.cpp depth_metrics.cpp gt_planes.cpp
          popup_eval.cpp segmentation_eval.cpp map_eval.cpp tops_eval.cpp
  DEPS popslam_popup popslam_synth popslam_segment popslam_lines popslam_io popslam_geometry popslam_core
       opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json spdlog::spdlog)
