#pragma once
// The motion between keyframes (Pop-up SLAM Sec. IV, the odometry factor):
// ORB feature odometry with PnP on the previous keyframes' pop-up depth
// (odometry/feature_odometry.h), an external metric odometry, a direct
// photometric alignment where the features fail, and the constant-velocity
// motion model. Each estimate is a motion with its square-root information.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "popslam/geometry/camera.h"
#include "popslam/mapping/object_top.h"
#include "popslam/odometry/direct_odometry.h"
#include "popslam/odometry/feature_odometry.h"
#include "popslam/odometry/photometric_alignment.h"
#include "popslam/pipeline/frame_input.h"
#include "popslam/pipeline/graph_builder.h"
#include "popslam/pipeline/keyframe_store.h"
#include "popslam/pipeline/slam_options.h"

namespace popslam {

/// The motion of a new keyframe from the previous one(s).
struct TrackedMotion {
  FeatureFrame features;            // this keyframe's (odometry.source = features)
  std::vector<cv::DMatch> matches;  // previous keyframe -> this one
  std::optional<OdometryEstimate> odometry;  // from the previous keyframe; none: the motion model
  std::string source;               // features | file | photometric | direct, when odometry is set
  std::string rejection;            // why a feature odometry estimate was not used
  bool map_depth = false;           // the estimate rests on depth from the map (odometry.map_depth_fallback)
  bool direct_overruled = false;    // hybrid: the features contradicted the direct motion and replaced it
  int inliers = 0;                  // of the feature odometry, also when rejected
  std::vector<MotionFactor> skip;   // from keyframes before the previous one (odometry.skip_keyframes)
  double ms = 0;
};

/// The backward PnP's rotation-only factor (odometry.backward_rotation_min_inliers).
struct BackwardRotation {
  MotionFactor factor;  // from the newest keyframe to the previous one, translation rows zero
  bool drop_vp = false; // the previous keyframe's vanishing-point prior held the wrong attitude
};

class MotionTracker {
 public:
  MotionTracker(const Camera& cam, const SlamOptions& opt) : cam_(cam), opt_(opt) {}

  /// The feature, file or direct odometry of keyframe k (k > 0: from the
  /// previous keyframes); the objects' tops for the feature depths are taken
  /// first. direct: the direct tracking of this frame against the previous
  /// keyframe (odometry.source = direct | hybrid; hybrid: the features where
  /// it failed).
  TrackedMotion track(int k, const cv::Mat& gray, const FrameInput& f, const KeyframeStore& kfs,
                      const GraphBuilder& g, const FrameTrack* direct = nullptr);
  /// The odometry factor's motion and square-root information from a direct
  /// tracking (odometry.direct: the alignment's information scaled, sigmas floored).
  OdometryEstimate direct_estimate(const FrameTrack& t) const;
  /// Constant velocity on the optimised poses: T_k = T_{k-1} (T_{k-2}^-1 T_{k-1}),
  /// damped, roll and pitch kept at T_{k-1}'s unless motion.attitude_velocity
  /// (k = 1: T_0).
  SE3 predict(int k, const KeyframeStore& kfs, const GraphBuilder& g) const;
  /// The motion model's factor from the previous keyframe to keyframe k.
  MotionFactor motion_model_factor(int k, const KeyframeStore& kfs, const GraphBuilder& g) const;
  /// Direct alignment of the previous keyframe's image and pop-up depth to
  /// gray from T_pred (odometry.photometric); sets motion on success.
  bool photometric(int k, const cv::Mat& gray, const SE3& T_pred, const KeyframeStore& kfs, const GraphBuilder& g,
                   TrackedMotion& motion);
  /// Where the previous keyframe's motion came from the motion model: its
  /// features PnP-ed on the newest keyframe's pop-up with the same matches; a
  /// strong consensus that puts its rotation farther than
  /// manhattan.rotation_agree_deg from its estimate gives a rotation factor.
  std::optional<BackwardRotation> backward_rotation(const KeyframeStore& kfs, const GraphBuilder& g,
                                                    const std::vector<cv::DMatch>& matches) const;

  /// Depth per feature of a keyframe: from the planes it lies on (its own
  /// re-popped measurements or their landmarks, odometry.depth); a floor
  /// feature on a mapped object's top takes the top's depth (odometry.object_tops).
  std::vector<double> feature_depths(const Keyframe& kd, const GraphBuilder& g) const;

 private:
  SE3 damped_motion(const SE3& T2, const SE3& T1) const;
  std::vector<Plane> planes_cam(const Keyframe& kd, const GraphBuilder& g) const;

  Camera cam_;
  const SlamOptions& opt_;
  // The objects' tops at the estimate before this keyframe's odometry: every
  // odometry of the keyframe uses them.
  std::vector<ObjectTop> odometry_tops_;
  PhotometricAligner aligner_;  // buffers reused from keyframe to keyframe
};

}  // namespace popslam
