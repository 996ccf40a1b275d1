#pragma once
// Loop closure by proximity: the older keyframes nearest to the predicted
// pose (centre within loop_closure.max_distance, optical axes within
// max_angle_deg, at least min_path back along the path) are matched like the
// previous keyframe (ratio test loop_closure.ratio); an estimate with
// min_inliers that agrees with the prediction (within max_correction of the
// path since the candidate: the drift grows with it, a far estimate is a
// wrong consensus) becomes an odometry factor from that keyframe.
#include <optional>
#include <vector>

#include "popslam/geometry/camera.h"
#include "popslam/odometry/feature_odometry.h"
#include "popslam/pipeline/graph_builder.h"
#include "popslam/pipeline/keyframe_store.h"
#include "popslam/pipeline/motion_tracker.h"
#include "popslam/pipeline/slam_options.h"
#include "popslam/pipeline/slam_stats.h"

namespace popslam {

class LoopCloser {
 public:
  LoopCloser(const Camera& cam, const SlamOptions& opt) : cam_(cam), opt_(opt) {}

  /// Loop factors from older keyframes to keyframe k (features cur, predicted
  /// at T_pred); counts attempts and closures in stats.
  std::vector<MotionFactor> find(int k, const FeatureFrame& cur, const SE3& T_pred, const std::optional<SE3>& T_gt,
                                 const KeyframeStore& kfs, const GraphBuilder& g, const MotionTracker& tracker,
                                 SlamStats& stats) const;

 private:
  Camera cam_;
  const SlamOptions& opt_;
};

}  // namespace popslam
