#pragma once
// Loop closure by proximity: the older keyframes nearest to the predicted
// pose (centre within loop_closure.max_distance, optical axes within
// max_angle_deg, at least min_path back along the path) are matched like the
// previous keyframe (ratio test loop_closure.ratio); an estimate with
// min_inliers that agrees with the prediction (within max_correction of the
// path since the candidate: the drift grows with it, a far estimate is a
// wrong consensus) becomes an odometry factor from that keyframe.
//
// With loop_closure.appearance the keyframes are also queried by their ORB
// words (appearance_candidates.h), which finds loops whatever the drift; the
// consistent candidate is verified by the same loop odometry, without the
// agreement of its position with the prediction (a large drift is exactly
// that case) but with stricter inlier and reprojection thresholds, and its
// rotation within appearance_max_rotation_deg (30) of the prediction's: the
// vanishing-point priors hold the rotation drift to a few degrees, while a
// look-alike place in a Manhattan building is 90 or 180 deg off (synthetic
// loop60: all 8 false loops accepted without the test were, the true ones
// within 2).
#include <memory>
#include <optional>
#include <vector>

#include "popslam/geometry/camera.h"
#include "popslam/odometry/feature_odometry.h"
#include "popslam/pipeline/appearance_candidates.h"
#include "popslam/pipeline/graph_builder.h"
#include "popslam/pipeline/keyframe_store.h"
#include "popslam/pipeline/motion_tracker.h"
#include "popslam/pipeline/slam_options.h"
#include "popslam/pipeline/slam_stats.h"

namespace popslam {

class LoopCloser {
 public:
  /// With loop_closure.appearance on, loads its vocabulary (InputError when
  /// missing or corrupt).
  LoopCloser(const Camera& cam, const SlamOptions& opt);

  /// Loop factors from older keyframes to keyframe k (features cur, predicted
  /// at T_pred); counts attempts and closures in stats. Keyframe k's words
  /// join the appearance database.
  std::vector<MotionFactor> find(int k, const FeatureFrame& cur, const SE3& T_pred, const std::optional<SE3>& T_gt,
                                 const KeyframeStore& kfs, const GraphBuilder& g, const MotionTracker& tracker,
                                 SlamStats& stats);

 private:
  void by_proximity(int k, const FeatureFrame& cur, const SE3& T_pred, const std::optional<SE3>& T_gt,
                    const KeyframeStore& kfs, const GraphBuilder& g, const MotionTracker& tracker, SlamStats& stats,
                    std::vector<MotionFactor>& out) const;
  void by_appearance(int k, const FeatureFrame& cur, const SE3& T_pred, const std::optional<SE3>& T_gt,
                     const KeyframeStore& kfs,
                     const GraphBuilder& g, const MotionTracker& tracker, SlamStats& stats,
                     std::vector<MotionFactor>& out);
  /// The geometric verification of both sources: the feature odometry from
  /// the old keyframe's features and pop-up depth to cur, with the loop's
  /// ratio test.
  OdometryEstimate verify(const Keyframe& old, const FeatureFrame& cur, const GraphBuilder& g,
                          const MotionTracker& tracker) const;

  Camera cam_;
  const SlamOptions& opt_;
  std::unique_ptr<AppearanceCandidates> appearance_;
};

}  // namespace popslam
