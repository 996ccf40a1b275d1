popslam_add_test(test_eval
  SOURCES test_trajectory_io.cpp test_ate_rpe.cpp test_depth_metrics.cpp test_gt_planes.cpp test_popup_eval.cpp
          test_segmentation_eval.cpp test_class_gt.cpp test_tops_eval.cpp
  DEPS popslam_eval)
# The run's top-down plot (pipeline/topdown_plot.h) on hostile trajectories.
popslam_add_test(test_topdown SOURCES test_topdown_plot.cpp DEPS popslam_pipeline)
