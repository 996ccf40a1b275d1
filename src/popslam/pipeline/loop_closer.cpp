#include "popslam/pipeline/loop_closer.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "popslam/geometry/so3.h"

namespace popslam {

namespace {
constexpr double kDeg = M_PI / 180.0;
}  // namespace

std::vector<MotionFactor> LoopCloser::find(int k, const FeatureFrame& cur, const SE3& T_pred,
                                           const std::optional<SE3>& T_gt, const KeyframeStore& kfs,
                                           const GraphBuilder& g, const MotionTracker& tracker, SlamStats& stats) const {
  const LoopClosureOptions& lo = opt_.loop_closure;
  std::vector<MotionFactor> out;
  if (!lo.enabled || opt_.odometry.source != OdometrySource::kFeatures || cur.keypoints.empty() || kfs.empty())
    return out;
  std::vector<std::pair<double, std::size_t>> cand;  // (distance, keyframe index)
  const Eigen::Vector3d axis = T_pred.rotation().col(2);
  // Path length from keyframe i to the prediction, at the current estimates.
  std::vector<double> path(kfs.size(), 0.0);
  double along = (T_pred.translation() - g.pose(kfs.back().pose).translation()).norm();
  for (std::size_t i = kfs.size(); i-- > 0;) {
    path[i] = along;
    if (i > 0) along += (g.pose(kfs[i].pose).translation() - g.pose(kfs[i - 1].pose).translation()).norm();
  }
  for (std::size_t i = 0; i < kfs.size(); ++i) {
    const Keyframe& kd = kfs[i];
    if (kd.features.keypoints.empty() || path[i] < lo.min_path) continue;
    const SE3& T = g.pose(kd.pose);
    const double dist = (T.translation() - T_pred.translation()).norm();
    const double angle = std::acos(std::clamp(T.rotation().col(2).dot(axis), -1.0, 1.0));
    if (dist <= lo.max_distance && angle <= lo.max_angle_deg * kDeg) cand.emplace_back(dist, i);
  }
  std::sort(cand.begin(), cand.end());
  if (static_cast<int>(cand.size()) > lo.candidates) cand.resize(static_cast<std::size_t>(lo.candidates));
  FeatureOdometryOptions fo = opt_.odometry.features;
  fo.ratio = lo.ratio;
  const bool log = spdlog::should_log(spdlog::level::debug);  // its strings are built only when shown
  for (const auto& [dist, i] : cand) {
    const Keyframe& kd = kfs[i];
    ++stats.loop_attempts;
    const OdometryEstimate e = estimate_odometry(cam_, kd.features, tracker.feature_depths(kd, g), cur, fo);
    double dt = 0, dr = 0;
    bool taken = false;
    if (e.ok) {
      const SE3 T_loop = g.pose(kd.pose) * e.T_prev_cur;
      dt = (T_loop.translation() - T_pred.translation()).norm();
      dr = rotation_angle_between(T_loop.rotation(), T_pred.rotation());
      taken = e.inliers >= lo.min_inliers && dt <= lo.max_correction * path[i] &&
              dr <= opt_.manhattan.rotation_agree_deg * kDeg;
      if (taken) {
        out.push_back({kd.pose, e.T_prev_cur, e.sqrt_info});
        ++stats.loop_closures;
      }
    }
    if (!log) continue;
    std::string what;
    if (!e.ok)
      what = fmt::format("{} ({} matches, {} with depth, {} RANSAC inliers)", e.failure, e.matches, e.with_depth,
                         e.ransac_inliers);
    else if (e.inliers < lo.min_inliers)
      what = fmt::format("{} inliers", e.inliers);
    else if (taken)
      what = fmt::format("added ({} inliers, {:.3f} m / {:.1f} deg from the prediction)", e.inliers, dt, dr / kDeg);
    else
      what = fmt::format("{:.3f} m / {:.1f} deg from the prediction", dt, dr / kDeg);
    if (e.ok && T_gt && kd.T_world_cam_gt) {  // judges the loop odometry apart from the graph
      const SE3 G = kd.T_world_cam_gt->inverse() * *T_gt;
      what += fmt::format(", vs gt {:.3f} m / {:.1f} deg", (e.T_prev_cur.translation() - G.translation()).norm(),
                          rotation_angle_between(e.T_prev_cur.rotation(), G.rotation()) / kDeg);
    }
    spdlog::debug("kf {} loop candidate kf {} ({:.2f} m): {}", k, i, dist, what);
  }
  return out;
}

}  // namespace popslam
