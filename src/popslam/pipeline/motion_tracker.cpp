#include "popslam/pipeline/motion_tracker.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "popslam/backend/plane_noise.h"
#include "popslam/core/timing.h"
#include "popslam/geometry/so3.h"
#include "popslam/odometry/feature_matching.h"
#include "popslam/pipeline/keyframe_support.h"
#include "popslam/pipeline/map_depth.h"
#include "popslam/pipeline/outputs.h"

namespace popslam {

namespace {

constexpr double kDeg = M_PI / 180.0;

}  // namespace

std::vector<Plane> MotionTracker::planes_cam(const Keyframe& kd, const GraphBuilder& g) const {
  std::vector<Plane> out;
  const SE3& T_world_kd = g.graph().pose(kd.pose);
  for (std::size_t i = 0; i < kd.planes.size(); ++i) {
    const int lm = i < kd.landmark.size() ? kd.landmark[i] : -1;
    if (opt_.odometry.depth == OdometryDepth::kLandmarks && lm >= 0 && g.map().at(lm).plane_world.coeffs().allFinite())
      out.push_back(g.map().at(lm).plane_world.transformed_to(T_world_kd));
    else
      out.push_back(kd.planes[i].plane_cam);
  }
  return out;
}

std::vector<double> MotionTracker::feature_depths(const Keyframe& kd, const GraphBuilder& g) const {
  std::vector<double> d = plane_depths(cam_, kd.features, planes_cam(kd, g));
  if (odometry_tops_.empty()) return d;
  std::vector<char> on_floor(d.size(), 0);
  for (std::size_t i = 0; i < d.size(); ++i) {
    const int p = kd.features.plane[i];
    on_floor[i] = p >= 0 && static_cast<std::size_t>(p) < kd.planes.size() &&
                  kd.planes[static_cast<std::size_t>(p)].label == PlaneLabel::kGround;
  }
  floor_depth_onto_tops(cam_, g.graph().pose(kd.pose), odometry_tops_, kd.features, on_floor, d);
  return d;
}

OdometryEstimate MotionTracker::direct_estimate(const FrameTrack& t) const {
  const DirectSlamOptions& d = opt_.odometry.direct;
  OdometryEstimate e;
  e.T_prev_cur = t.T_cur_key.inverse();
  // The alignment's information is of xi in T_cur_key = exp(xi) T^; the
  // factor's residual Log(Z^-1 T_a^-1 T_b) with Z^-1 = T_cur_key is
  // Log(exp(xi) ...), xi to first order: the same information.
  Matrix6d info = d.information_scale * t.information;
  // Floors: per axis at most 1 / min_sigma^2 (the eigenvalues clamped).
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (info + info.transpose()));
  if (es.info() != Eigen::Success || !info.allFinite()) return e;
  const double it = 1 / (d.min_sigma_translation * d.min_sigma_translation);
  const double ir = 1 / std::pow(d.min_sigma_rotation_deg * kDeg, 2);
  // Translation rows first in both (rho, omega); a mixed eigenvector is
  // clamped by the bound of its larger part.
  Eigen::Matrix<double, 6, 1> ev = es.eigenvalues();
  for (int i = 0; i < 6; ++i) {
    const Eigen::Matrix<double, 6, 1> v = es.eigenvectors().col(i);
    const double cap = v.head<3>().squaredNorm() >= 0.5 ? it : ir;
    ev(i) = std::clamp(ev(i), 1e-6, cap);
  }
  const Matrix6d clamped = es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
  Eigen::LLT<Matrix6d> llt(clamped);
  if (llt.info() != Eigen::Success) return e;
  e.sqrt_info = llt.matrixU();
  e.ok = e.T_prev_cur.all_finite() && e.sqrt_info.allFinite();
  e.inliers = static_cast<int>(t.inlier_fraction * 100);
  return e;
}

TrackedMotion MotionTracker::track(int k, const cv::Mat& gray, const FrameInput& f, const KeyframeStore& kfs,
                                   const GraphBuilder& g, const FrameTrack* direct) {
  const auto t0 = std::chrono::steady_clock::now();
  TrackedMotion m;
  const FeatureOdometryOptions& fo = opt_.odometry.features;
  if (direct && direct->ok && k > 0) {
    OdometryEstimate e = direct_estimate(*direct);
    if (e.ok) {
      m.odometry = e;
      m.source = "direct";
    } else {
      m.rejection = "direct information not positive";
    }
  } else if (direct && k > 0) {
    m.rejection = "direct tracking lost: " + direct->reason;
  }
  const bool features = opt_.odometry.source == OdometrySource::kFeatures || opt_.odometry.source == OdometrySource::kHybrid;
  if (features && !gray.empty()) {
    m.features = extract_features(gray, fo);
    if (opt_.odometry.object_tops && k > 0) odometry_tops_ = g.current_object_tops(kfs);
    // Hybrid: the features' odometry where the direct tracking is lost, and
    // in place of a direct motion it contradicts (an alignment that settled
    // in a wrong basin still looks converged).
    if (k > 0 && (!m.odometry || opt_.odometry.source == OdometrySource::kHybrid)) {
      const Keyframe& prev = kfs.back();
      const SE3& T_world_prev = g.graph().pose(prev.pose);
      m.matches = match_features(prev.features, m.features, fo);
      std::vector<double> prev_depth = feature_depths(prev, g);
      OdometryEstimate e = estimate_odometry(cam_, prev.features, prev_depth, m.features, m.matches, fo);
      if (!e.ok && e.with_depth < fo.min_inliers && opt_.odometry.map_depth_fallback) {
        // The previous keyframe's own pop-up covers too few of the matches
        // (the floor left the view, no wall popped): its other features get
        // depth from the map's landmarks at its pose, and the estimate is
        // tried again. Not where its own depth was enough but the consensus
        // was not: retries there went wrong (docs/experiments/odometry_depth.md).
        const int added = fill_depth_from_map(cam_, T_world_prev, renderable_planes(g.map().landmarks()), prev.features,
                                              opt_.popup.max_depth, opt_.popup.near_clip, prev_depth);
        if (added > 0) {
          const std::string own_failure = e.failure;
          e = estimate_odometry(cam_, prev.features, prev_depth, m.features, m.matches, fo);
          spdlog::debug("kf {} odometry on the keyframe's own depth failed ({}): {} more features with depth from the map", k,
                        own_failure, added);
          m.map_depth = e.ok;
        }
      }
      m.inliers = e.inliers;
      if (spdlog::should_log(spdlog::level::debug))  // its strings are built only when shown
        spdlog::debug("kf {} odometry: {} matches, {} with depth, {} inliers{}, rms {:.2f} px{}{}", k, e.matches,
                      e.with_depth, e.ok ? e.inliers : e.ransac_inliers,
                      e.guided_matches > 0 ? fmt::format(" ({} of {} matches by projection, {})", e.guided ? e.inliers : 0,
                                                         e.guided_matches, e.guided ? "taken" : "not taken")
                                           : std::string(),
                      e.rms_px, e.ok ? "" : " (motion model: ", e.ok ? "" : e.failure + ")");
      for (int j = 2; j <= opt_.odometry.skip_keyframes + 1 && j <= static_cast<int>(kfs.size()); ++j) {
        const Keyframe& pp = kfs[kfs.size() - static_cast<std::size_t>(j)];
        if (pp.features.points.empty()) continue;
        const OdometryEstimate e2 = estimate_odometry(cam_, pp.features, feature_depths(pp, g), m.features, fo);
        if (e2.ok) m.skip.push_back({pp.pose, e2.T_prev_cur, e2.sqrt_info});
        if (spdlog::should_log(spdlog::level::debug))  // as above: its string is built only when shown
          spdlog::debug("kf {} odometry from {} keyframes back: {} matches, {} with depth, {}", k, j, e2.matches,
                        e2.with_depth, e2.ok ? std::to_string(e2.inliers) + " inliers" : e2.failure);
      }
      if (e.ok && m.odometry) {
        const DirectSlamOptions& d = opt_.odometry.direct;
        const SE3& a = m.odometry->T_prev_cur;
        const double dt = (a.translation() - e.T_prev_cur.translation()).norm();
        const double dr = rotation_angle_between(a.rotation(), e.T_prev_cur.rotation());
        if (dr > d.hybrid_max_rotation_deg * kDeg ||
            dt > d.hybrid_max_translation + d.hybrid_relative_translation * e.T_prev_cur.translation().norm()) {
          spdlog::debug("kf {} direct motion overruled by the features ({} inliers): {:.3f} m, {:.2f} deg apart", k,
                        e.inliers, dt, dr / kDeg);
          m.odometry = e;
          m.source = "features";
          m.direct_overruled = true;
        }
      } else if (e.ok) {
        m.odometry = e;
        m.source = "features";
      } else if (!m.odometry) {
        m.rejection = e.failure;
      }
    }
  }
  if (opt_.odometry.source == OdometrySource::kFile && k > 0 && f.T_odom_cam && kfs.back().T_odom_cam) {
    // Relative motions do not depend on the odometry's world frame.
    OdometryEstimate e;
    e.ok = true;
    e.T_prev_cur = kfs.back().T_odom_cam->inverse() * *f.T_odom_cam;
    e.sqrt_info = pose_sqrt_information(Eigen::Vector3d::Constant(opt_.odometry.file.sigma_translation),
                                        Eigen::Vector3d::Constant(opt_.odometry.file.sigma_rotation_deg * kDeg));
    if (e.T_prev_cur.all_finite()) {
      m.odometry = e;
      m.source = "file";
    }
  }
  m.ms = ms_since(t0);
  return m;
}

SE3 MotionTracker::predict(int k, const KeyframeStore& kfs, const GraphBuilder& g) const {
  if (k == 1) return g.pose(kfs[0].pose);
  const SE3 T1 = g.pose(kfs[static_cast<std::size_t>(k - 1)].pose);
  const SE3 T2 = g.pose(kfs[static_cast<std::size_t>(k - 2)].pose);
  const SE3 T = T1 * damped_motion(T2, T1);
  if (opt_.motion.attitude_velocity) return T;
  // Roll and pitch of a hand-held or walking camera oscillate about level:
  // extrapolating their rate doubles every tilt error or jitter. Keep the
  // last pose's up direction and the predicted heading and translation.
  return with_camera_up(T, T1.rotation().transpose() * Eigen::Vector3d::UnitZ());
}

MotionFactor MotionTracker::motion_model_factor(int k, const KeyframeStore& kfs, const GraphBuilder& g) const {
  MotionFactor f;
  f.from = kfs.back().pose;
  // The motion model's relative motion (the same as the prediction's).
  f.T_from_to = g.pose(kfs.back().pose).inverse() * predict(k, kfs, g);
  // At the second keyframe there is no velocity yet: "no motion" is a guess,
  // not a constant-velocity prediction.
  const double st = k == 1 ? opt_.motion.first_motion_sigma_translation : opt_.motion.sigma_translation;
  f.sqrt_info = pose_sqrt_information(Eigen::Vector3d::Constant(st),
                                      Eigen::Vector3d::Constant(opt_.motion.sigma_rotation_deg * kDeg));
  return f;
}

SE3 MotionTracker::damped_motion(const SE3& T2, const SE3& T1) const {
  const SE3 d = T2.inverse() * T1;
  if (opt_.motion.damping == 1.0) return d;
  return SE3::exp(opt_.motion.damping * d.log());
}

bool MotionTracker::photometric(int k, const cv::Mat& gray, const SE3& T_pred, const KeyframeStore& kfs,
                                const GraphBuilder& g, TrackedMotion& motion) {
  const PhotometricFallbackOptions& po = opt_.odometry.photometric;
  if (!po.enabled || motion.odometry || k == 0 || opt_.odometry.source != OdometrySource::kFeatures || gray.empty() ||
      kfs.back().gray.empty() || kfs.back().support.rows != gray.rows)
    return false;
  const auto t0 = std::chrono::steady_clock::now();
  const Keyframe& prev = kfs.back();
  const SE3 T_prev = g.pose(prev.pose);
  // The previous keyframe's own pop-up pixels on the optimised landmark
  // planes at its current pose estimate.
  const cv::Mat depth =
      render_support(cam_, T_prev, g.map().landmarks(), prev.support, opt_.popup.max_depth, opt_.popup.near_clip).depth;
  const SE3 T_init = T_pred.inverse() * T_prev;  // T_cur_prev
  const PhotometricAlignmentResult pa = aligner_.align(cam_, prev.gray, depth, gray, T_init, po.alignment);
  const double dR = rotation_angle_between(T_init.rotation(), pa.T_cur_ref.rotation());
  const bool use = pa.ok && dR <= po.max_rotation_change_deg * kDeg;
  spdlog::debug("kf {} direct alignment: {} points, inliers {:.2f}, rms {:.1f}, rotation change {:.2f} deg{}", k, pa.points,
                pa.inlier_fraction, pa.rms, dR / kDeg, use ? "" : " (not used)");
  bool taken = false;
  if (use) {
    OdometryEstimate e;
    e.ok = true;
    e.T_prev_cur = pa.T_cur_ref.inverse();
    e.sqrt_info = pose_sqrt_information(Eigen::Vector3d::Constant(po.sigma_translation),
                                        Eigen::Vector3d::Constant(po.sigma_rotation_deg * kDeg));
    if (e.T_prev_cur.all_finite()) {
      motion.odometry = e;
      motion.source = "photometric";
      taken = true;
    }
  }
  motion.ms += ms_since(t0);
  return taken;
}

std::optional<BackwardRotation> MotionTracker::backward_rotation(const KeyframeStore& kfs, const GraphBuilder& g,
                                                                 const std::vector<cv::DMatch>& matches) const {
  const Keyframe& cur = kfs.back();
  const Keyframe& prev = kfs[kfs.size() - 2];
  // An odometry to the previous keyframe held its attitude to its
  // predecessor's (and the vanishing points agreed, or it was refused).
  if (prev.odometry || cur.planes.empty() || cur.features.points.empty() || prev.features.points.empty())
    return std::nullopt;
  std::vector<Plane> cur_planes;
  for (const PoppedPlane& p : cur.planes) cur_planes.push_back(p.plane_cam);
  std::vector<cv::DMatch> reversed;
  reversed.reserve(matches.size());
  for (const cv::DMatch& d : matches) reversed.emplace_back(d.trainIdx, d.queryIdx, d.distance);
  // Its own re-popped planes, not odometry.depth's landmarks: this pop-up is
  // what disagrees with the previous attitude.
  const OdometryEstimate e = estimate_odometry(cam_, cur.features, plane_depths(cam_, cur.features, cur_planes),
                                               prev.features, reversed, opt_.odometry.features);  // T_prev_cur is T_cur_prev
  if (!e.ok || e.inliers < opt_.odometry.backward_rotation_min_inliers) return std::nullopt;
  const Eigen::Matrix3d R_prev = (g.pose(cur.pose) * e.T_prev_cur).rotation();
  const double agree = opt_.manhattan.rotation_agree_deg * kDeg;
  const double off = rotation_angle_between(R_prev, g.pose(prev.pose).rotation());
  if (off <= agree) return std::nullopt;
  BackwardRotation b;
  b.factor.from = cur.pose;
  b.factor.T_from_to = e.T_prev_cur;
  b.factor.sqrt_info = e.sqrt_info;
  b.factor.sqrt_info.topRows<3>().setZero();
  // Its own vanishing-point rotation held the wrong attitude (TUM cabinet
  // keyframe 20: 9.3 deg off).
  b.drop_vp = opt_.odometry.backward_rotation_drops_vp && prev.vp_prior >= 0 &&
              rotation_angle_between(R_prev, prev.vp_R) > agree;
  if (spdlog::should_log(spdlog::level::debug)) {
    std::string gt;
    if (cur.T_world_cam_gt && prev.T_world_cam_gt) {
      const SE3 G = cur.T_world_cam_gt->inverse() * *prev.T_world_cam_gt;
      gt = fmt::format(", {:.2f} deg from the gt motion", rotation_angle_between(e.T_prev_cur.rotation(), G.rotation()) / kDeg);
    }
    spdlog::debug("kf {} backward PnP: {} inliers, the previous keyframe {:.1f} deg from its estimate{}: rotation factor{}",
                  kfs.size() - 1, e.inliers, off / kDeg, gt, b.drop_vp ? ", its vp rotation dropped" : "");
  }
  return b;
}

}  // namespace popslam
