popslam_add_test(test_eval
  SOURCES test_trajectory_io.cpp test_ate_rpe.cpp test_depth_metrics.cpp test_gt_planes.cpp test_popup_eval.cpp
          test_segmentation_eval.cpp
  DEPS popslam_eval)
