#pragma once
// Camera attitude from the Manhattan vanishing points (Pop-up SLAM Sec.
// III-C: gravity from the vertical vanishing point; here also the full
// rotation in a Manhattan scene): the start's gravity, a roll/pitch prior and
// a rotation prior whose yaw is drift-free, the Manhattan frame in the world
// kept as the mean over the keyframes that used it. A rotation far from the
// prediction is arbitrated by the feature matches.
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "popslam/backend/plane_graph.h"
#include "popslam/geometry/camera.h"
#include "popslam/lines/line_segment.h"
#include "popslam/odometry/feature_odometry.h"
#include "popslam/pipeline/frame_input.h"
#include "popslam/pipeline/slam_options.h"
#include "popslam/popup/vanishing_points.h"

namespace popslam {

/// T_world_cam in a z-up world with yaw 0 (world y = camera forward projected
/// onto the floor), camera at (0, 0, height): R_wc^T e_z = up_cam (the start
/// for start.from = vp; up_cam from the vertical vanishing point, Sec. III-C eq. (4)).
SE3 pose_from_up(const Eigen::Vector3d& up_cam, double height);

/// What the vanishing points did to a keyframe's prediction.
struct AttitudeUpdate {
  SE3 T_pred;                                   // the prediction, corrected
  std::optional<std::pair<SE3, Eigen::Matrix<double, 6, 6>>> prior;  // a pose prior (rotation rows only)
  std::optional<Eigen::Matrix3d> R_manhattan_cam;  // the sample Rz(i) R_mc of a used rotation
  bool odometry_contradicted = false;           // the feature odometry's rotation was refused
};

/// What the rotation arbitration may look at: the matches to the previous keyframe.
struct ArbitrationInput {
  const FeatureFrame* prev_features = nullptr;
  const FeatureFrame* features = nullptr;
  const std::vector<cv::DMatch>* matches = nullptr;
  Eigen::Matrix3d R_world_prev = Eigen::Matrix3d::Identity();
  bool has_odometry = false;  // the prediction came from an odometry
};

class ManhattanAttitude {
 public:
  ManhattanAttitude(const Camera& cam, const SlamOptions& opt) : cam_(cam), opt_(opt) {}

  /// The Manhattan frame of an image's lines; with up_cam, the vertical is
  /// the axis nearest that predicted up.
  VanishingPointResult estimate(const LineSegments& lines, const std::optional<Eigen::Vector3d>& up_cam) const;
  /// The first pose: the ground truth's (start.from = gt), or roll/pitch from
  /// the vertical vanishing point at start.camera_height, else a level camera.
  /// init names which ("gt", "vp", "level").
  /// up_override: the world up in this camera to start from instead of the
  /// vanishing point's (init "vp-keyframes").
  SE3 initial_pose(const FrameInput& f, const VanishingPointResult& vp, std::string& init,
                   const std::optional<Eigen::Vector3d>& up_override = std::nullopt) const;
  /// Keyframe k's prediction corrected by the vanishing points (the
  /// roll/pitch prior manhattan.attitude_sigma_deg, then the rotation prior
  /// manhattan.rotation_sigma_deg with its arbitration); motion_model is the
  /// prediction to fall back on when the odometry's rotation is refused.
  AttitudeUpdate correct(int k, const VanishingPointResult& vp, const SE3& T_pred, const std::optional<SE3>& T_gt,
                         const ArbitrationInput& arb, const std::function<SE3()>& motion_model);
  /// Adds a used rotation's sample of the Manhattan frame and updates the
  /// frame as the chordal mean of the samples at the current poses.
  void add_sample(PoseId pose, const Eigen::Matrix3d& R_manhattan_cam, const PlaneGraph& graph);

 private:
  std::optional<Eigen::Matrix3d> rotation(const VanishingPointResult& vp, const Eigen::Matrix3d& R_pred, bool first);
  Eigen::Matrix3d level(const Eigen::Matrix3d& M) const;

  Camera cam_;
  const SlamOptions& opt_;
  // World-from-Manhattan rotation (manhattan.rotation_sigma_deg > 0): first
  // from the first keyframe's vanishing points and its initial pose, then the
  // mean over the keyframes that used it. When the first keyframe has no
  // usable estimate the option stays inactive.
  std::optional<Eigen::Matrix3d> R_world_manhattan_;
  std::optional<Eigen::Matrix3d> manhattan_first_;
  // Keyframes whose rotation was used, with its Rz(i) R_mc.
  std::vector<std::pair<PoseId, Eigen::Matrix3d>> samples_;
};

}  // namespace popslam
