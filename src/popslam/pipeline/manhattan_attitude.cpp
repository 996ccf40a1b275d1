#include "popslam/pipeline/manhattan_attitude.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "popslam/core/error.h"
#include "popslam/geometry/so3.h"

namespace popslam {

namespace {

constexpr double kDeg = M_PI / 180.0;
// Fewer matches cannot tell two rotations apart (8: the classical minimum
// for a two-view geometry with a margin over the 2 a translation needs).
constexpr int kMinArbitrationMatches = 8;

// Segments assigned to each Manhattan axis (x, y, vertical).
std::array<int, 3> segments_per_axis(const VanishingPointResult& vp) {
  std::array<int, 3> n{0, 0, 0};
  for (int a : vp.assignment)
    if (a >= 0 && a < 3) ++n[static_cast<std::size_t>(a)];
  return n;
}

struct UpDirection {
  Eigen::Vector3d up_cam;  // unit world up in the camera frame
  int inliers = 0;
};
// World up from the Manhattan vanishing points: one estimator for the start
// and the attitude prior (docs/experiments/vanishing_points.md).
std::optional<UpDirection> up_direction(const VanishingPointResult& r) {
  if (!r.ok) return std::nullopt;
  return UpDirection{r.R_world_cam.row(2).transpose().normalized(), r.inliers};
}

}  // namespace

SE3 pose_from_up(const Eigen::Vector3d& up_cam, double height) {
  const Eigen::Vector3d z = up_cam.normalized();
  Eigen::Vector3d y = Eigen::Vector3d::UnitZ() - z.z() * z;  // camera forward on the floor
  if (y.norm() < 1e-6) y = Eigen::Vector3d::UnitY() - z.y() * z;
  y.normalize();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d Rt;  // R_wc^T: columns are the world axes in the camera frame
  Rt.col(0) = x;
  Rt.col(1) = y;
  Rt.col(2) = z;
  return SE3(Eigen::Matrix3d(Rt.transpose()), Eigen::Vector3d(0, 0, height));
}

VanishingPointResult ManhattanAttitude::estimate(const LineSegments& lines,
                                                 const std::optional<Eigen::Vector3d>& up_cam) const {
  if (lines.empty()) return {};
  if (up_cam) return estimate_manhattan_rotation(cam_, lines, opt_.manhattan.vanishing_points, *up_cam);
  return estimate_manhattan_rotation(cam_, lines, opt_.manhattan.vanishing_points);
}

SE3 ManhattanAttitude::initial_pose(const FrameInput& f, const VanishingPointResult& vp, std::string& init,
                                    const std::optional<Eigen::Vector3d>& up_override) const {
  const double h = opt_.start.camera_height;
  if (opt_.start.from == StartMode::kGroundTruth) {
    if (!f.T_world_cam_gt)
      throw Error("start.from = gt needs a ground-truth pose for the first keyframe (" + f.stem + ")");
    init = "gt";
    return *f.T_world_cam_gt;
  }
  if (up_override) {
    init = "vp-keyframes";
    spdlog::info("init from the first keyframes' vanishing points, camera height {} m", h);
    return pose_from_up(*up_override, h);
  }
  if (const auto up = up_direction(vp)) {
    init = "vp";
    spdlog::info("init from the vertical vanishing point ({} segments), camera height {} m", up->inliers, h);
    return pose_from_up(up->up_cam, h);
  }
  init = "level";
  spdlog::warn("too few vertical lines for a vanishing point: starting from a level camera at {} m", h);
  return pose_from_up(Eigen::Vector3d(0, -1, 0), h);
}

// Camera rotation from the Manhattan frame: R_wm Rz(i 90 deg) R_mc, the
// candidate i closest to the prediction. nullopt without a usable estimate.
std::optional<Eigen::Matrix3d> ManhattanAttitude::rotation(const VanishingPointResult& vp, const Eigen::Matrix3d& R_pred,
                                                           bool first) {
  if (!vp.ok) return std::nullopt;
  const std::array<int, 3> per_axis = segments_per_axis(vp);
  const int horizontal = per_axis[0] + per_axis[1];
  if (horizontal < opt_.manhattan.rotation_min_horizontal) return std::nullopt;
  const Eigen::Matrix3d R_mc = vp.R_world_cam;
  if (!R_world_manhattan_) {
    if (first) R_world_manhattan_ = manhattan_first_ = level(R_pred * R_mc.transpose());
    return std::nullopt;
  }
  double best = 1e9;
  Eigen::Matrix3d R_best;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(i * M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_mc;
    const Eigen::Matrix3d R = *R_world_manhattan_ * Rz;
    const double ang = rotation_angle_between(R_pred, R);
    if (ang < best) {
      best = ang;
      R_best = R;
    }
  }
  if (best > opt_.manhattan.rotation_gate_deg * kDeg) return std::nullopt;
  return R_best;
}

// The rotation about the world z nearest (chordal) to M, when
// manhattan.vertical_is_world_up: Rz(psi) maximising trace(Rz^T M). Without
// it the frame's vertical is the first keyframe's vanishing point, and the
// rotation prior holds every camera to that image's tilt error.
Eigen::Matrix3d ManhattanAttitude::level(const Eigen::Matrix3d& M) const {
  if (!opt_.manhattan.vertical_is_world_up) return M;
  const double psi = std::atan2(M(1, 0) - M(0, 1), M(0, 0) + M(1, 1));
  return Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// The Manhattan frame in the world as the chordal mean of the samples at the
// current pose estimates: the first keyframe's vanishing-point error is
// averaged out instead of biasing every later rotation.
void ManhattanAttitude::add_sample(PoseId pose, const Eigen::Matrix3d& R_manhattan_cam, const PlaneGraph& graph) {
  samples_.emplace_back(pose, R_manhattan_cam);
  if (!manhattan_first_) return;
  Eigen::Matrix3d S = *manhattan_first_;  // the first keyframe's sample
  for (const auto& [p, Rz] : samples_) S += graph.pose(p).rotation() * Rz.transpose();
  if (opt_.manhattan.vertical_is_world_up) {
    R_world_manhattan_ = level(S);
    return;
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1;
    R = U * svd.matrixV().transpose();
  }
  if (R.allFinite()) R_world_manhattan_ = R;
}

AttitudeUpdate ManhattanAttitude::correct(int k, const VanishingPointResult& vp, const SE3& T_pred_in,
                                          const std::optional<SE3>& T_gt, const ArbitrationInput& arb,
                                          const std::function<SE3()>& motion_model) {
  using Matrix6d = Eigen::Matrix<double, 6, 6>;
  const ManhattanOptions& mo = opt_.manhattan;
  AttitudeUpdate out;
  SE3 T_pred = T_pred_in;
  // Roll/pitch from vanishing points (optional, not in the paper, which has
  // no attitude measurement): corrects the prediction and adds a prior.
  if (mo.attitude_sigma_deg > 0 && k > 0) {
    if (const auto up = up_direction(vp)) {
      const Eigen::Vector3d u_pred = T_pred.rotation().transpose() * Eigen::Vector3d::UnitZ();
      const double ang = std::acos(std::clamp(u_pred.dot(up->up_cam), -1.0, 1.0));
      if (T_gt) {
        const Eigen::Vector3d u_gt = T_gt->rotation().transpose() * Eigen::Vector3d::UnitZ();
        spdlog::debug("kf {} vp: {} inliers, vs prediction {:.2f} deg, vs gt {:.2f} deg (prediction vs gt {:.2f})", k,
                      up->inliers, ang / kDeg, std::acos(std::clamp(u_gt.dot(up->up_cam), -1.0, 1.0)) / kDeg,
                      std::acos(std::clamp(u_gt.dot(u_pred), -1.0, 1.0)) / kDeg);
      }
      if (ang < mo.attitude_gate_deg * kDeg) {
        const SE3 P = with_camera_up(T_pred, up->up_cam);  // yaw kept
        // Information only on the body-frame rotations that tilt the up vector.
        const Eigen::Vector3d a = up->up_cam.unitOrthogonal(), b = up->up_cam.cross(a);
        Matrix6d L = Matrix6d::Zero();
        L.block<1, 3>(3, 3) = a.transpose() / (mo.attitude_sigma_deg * kDeg);
        L.block<1, 3>(4, 3) = b.transpose() / (mo.attitude_sigma_deg * kDeg);
        out.prior.emplace(P, L);
        T_pred = P;
      }
    }
  }
  // Full rotation from the Manhattan vanishing points (optional, not in the
  // paper): drift-free yaw in a Manhattan scene, so association survives fast
  // turns the motion model cannot follow.
  if (mo.rotation_sigma_deg > 0) {
    auto R = rotation(vp, T_pred.rotation(), k == 0);
    const double agree = mo.rotation_agree_deg * kDeg;
    // A rotation far from the prediction is either the correction of a fast
    // turn or a wrong Manhattan estimate (few lines, a non-Manhattan object):
    // the feature matches decide, through how many of them each rotation
    // explains. Without enough matches, a prediction that came from an
    // odometry is kept.
    if (R && k > 0 && rotation_angle_between(T_pred.rotation(), *R) > agree) {
      const std::array<int, 3> per_axis = segments_per_axis(vp);
      const std::size_t n_matches = arb.matches ? arb.matches->size() : 0;
      if (*std::min_element(per_axis.begin(), per_axis.end()) < mo.rotation_far_min_segments) {
        spdlog::debug("kf {} vp rotation far from the prediction on {} / {} / {} segments: refused", k, per_axis[0],
                      per_axis[1], per_axis[2]);
        R.reset();
      } else if (static_cast<int>(n_matches) >= kMinArbitrationMatches) {
        const Eigen::Matrix3d& R_prev = arb.R_world_prev;
        const FeatureOdometryOptions& fo = opt_.odometry.features;
        const int s_vp = epipolar_support(cam_, *arb.prev_features, *arb.features, *arb.matches,
                                          R->transpose() * R_prev, fo);
        const int s_pred = epipolar_support(cam_, *arb.prev_features, *arb.features, *arb.matches,
                                            T_pred.rotation().transpose() * R_prev, fo);
        spdlog::debug("kf {} vp rotation {:.1f} deg from the prediction: epipolar support {} vs {} of {} matches", k,
                      rotation_angle_between(T_pred.rotation(), *R) / kDeg, s_vp, s_pred, n_matches);
        // Support counts of a few dozen poor matches are noisy: only a clear
        // loss (under half the prediction's) rejects the vanishing points.
        if (2 * s_vp < s_pred) R.reset();
      } else if (arb.has_odometry) {
        R.reset();
      }
    }
    if (R && k > 0) {
      if (T_gt)
        spdlog::debug("kf {} vp rotation: {:.2f} deg from gt (prediction {:.2f} deg)", k,
                      rotation_angle_between(T_gt->rotation(), *R) / kDeg,
                      rotation_angle_between(T_gt->rotation(), T_pred.rotation()) / kDeg);
      // A feature odometry whose rotation the vanishing points contradict
      // (and the matches did not overrule them) has fit wrong-depth points:
      // its translation is not trusted either.
      if (arb.has_odometry && rotation_angle_between(T_pred.rotation(), *R) > agree) {
        spdlog::debug("kf {} feature odometry contradicted by the vanishing points: motion model", k);
        out.odometry_contradicted = true;
        T_pred = motion_model();
      }
      T_pred = SE3(*R, Eigen::Vector3d(T_pred.translation()));
      out.R_manhattan_cam = Eigen::Matrix3d(R_world_manhattan_->transpose() * *R);
      Matrix6d L = Matrix6d::Zero();
      L.block<3, 3>(3, 3) = Eigen::Matrix3d::Identity() / (mo.rotation_sigma_deg * kDeg);
      out.prior.emplace(T_pred, L);
    }
  }
  out.T_pred = T_pred;
  return out;
}

}  // namespace popslam
