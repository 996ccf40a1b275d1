#include "popslam/pipeline/loop_closer.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <utility>

#include "popslam/geometry/so3.h"

namespace popslam {

namespace {
constexpr double kDeg = M_PI / 180.0;
std::string odometry_failure(const OdometryEstimate& e) {
  return fmt::format("{} ({} matches, {} with depth, {} RANSAC inliers)", e.failure, e.matches, e.with_depth,
                     e.ransac_inliers);
}
}  // namespace

LoopCloser::LoopCloser(const Camera& cam, const SlamOptions& opt) : cam_(cam), opt_(opt) {
  if (opt.loop_closure.enabled && opt.loop_closure.appearance)
    appearance_ = std::make_unique<AppearanceCandidates>(opt.loop_closure);
}

OdometryEstimate LoopCloser::verify(const Keyframe& old, const FeatureFrame& cur, const GraphBuilder& g,
                                    const MotionTracker& tracker) const {
  FeatureOdometryOptions fo = opt_.odometry.features;
  fo.ratio = opt_.loop_closure.ratio;
  return estimate_odometry(cam_, old.features, tracker.feature_depths(old, g), cur, fo);
}

std::vector<MotionFactor> LoopCloser::find(int k, const FeatureFrame& cur, const SE3& T_pred,
                                           const std::optional<SE3>& T_gt, const KeyframeStore& kfs,
                                           const GraphBuilder& g, const MotionTracker& tracker, SlamStats& stats) {
  const LoopClosureOptions& lo = opt_.loop_closure;
  std::vector<MotionFactor> out;
  if (!lo.enabled || opt_.odometry.source != OdometrySource::kFeatures) return out;
  if (lo.proximity && !cur.points.empty() && !kfs.empty())
    by_proximity(k, cur, T_pred, T_gt, kfs, g, tracker, stats, out);
  if (appearance_) {
    const auto t0 = std::chrono::steady_clock::now();
    by_appearance(k, cur, T_pred, T_gt, kfs, g, tracker, stats, out);
    stats.stage_ms["loop_appearance"].push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return out;
}

void LoopCloser::by_appearance(int k, const FeatureFrame& cur, const SE3& T_pred, const std::optional<SE3>& T_gt,
                               const KeyframeStore& kfs, const GraphBuilder& g, const MotionTracker& tracker,
                               SlamStats& stats, std::vector<MotionFactor>& out) {
  const LoopClosureOptions& lo = opt_.loop_closure;
  // Database ids are keyframe indices: the keyframe about to be stored is kfs.size().
  const int id = static_cast<int>(kfs.size());
  const std::optional<PlaceMatch> c = appearance_->next(id, cur.descriptors, stats.appearance);
  if (!c) return;
  const Keyframe& kd = kfs[static_cast<std::size_t>(c->id)];
  // The proximity closer has already linked this pair: one factor is enough.
  for (const MotionFactor& f : out)
    if (f.from == kd.pose) return;
  ++stats.appearance.candidates;
  const OdometryEstimate e = verify(kd, cur, g, tracker);
  std::string rejected;
  if (!e.ok)
    rejected = "odometry: " + e.failure;
  else if (e.inliers < lo.appearance_min_inliers)
    rejected = "inliers";
  else if (e.rms_px > lo.appearance_max_rms_px)
    rejected = "rms";
  else if (rotation_angle_between((g.pose(kd.pose) * e.T_prev_cur).rotation(), T_pred.rotation()) >
           lo.appearance_max_rotation_deg * kDeg)
    rejected = "rotation";
  // The loop's error against the GT relative pose (-1 = no GT); plain
  // doubles, not an optional, which GCC 12 takes for uninitialised in fmt.
  double gt_m = -1, gt_deg = -1;
  if (e.ok)
    if (const auto gt = motion_error_vs_gt(e.T_prev_cur, kd.T_world_cam_gt, T_gt)) gt_m = gt->first, gt_deg = gt->second;
  if (rejected.empty()) {
    out.push_back({kd.pose, e.T_prev_cur, e.sqrt_info});
    ++stats.loop_closures;
    ++stats.appearance.accepted;
    stats.appearance.loops.push_back({k, c->id, c->score, gt_m, gt_deg});
  } else {
    ++stats.appearance.rejected[rejected];
  }
  if (!spdlog::should_log(spdlog::level::debug)) return;  // its strings are built only when shown
  std::string what = !e.ok ? odometry_failure(e)
                           : fmt::format("{} ({} inliers, rms {:.2f} px)", rejected.empty() ? "added" : "rejected: " + rejected,
                                         e.inliers, e.rms_px);
  if (gt_m >= 0) what += fmt::format(", vs gt {:.3f} m / {:.1f} deg", gt_m, gt_deg);
  spdlog::debug("kf {} appearance loop candidate kf {} (score {:.2f}): {}", k, c->id, c->score, what);
}

void LoopCloser::by_proximity(int k, const FeatureFrame& cur, const SE3& T_pred, const std::optional<SE3>& T_gt,
                              const KeyframeStore& kfs, const GraphBuilder& g, const MotionTracker& tracker,
                              SlamStats& stats, std::vector<MotionFactor>& out) const {
  const LoopClosureOptions& lo = opt_.loop_closure;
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
    if (kd.features.points.empty() || path[i] < lo.min_path) continue;
    const SE3& T = g.pose(kd.pose);
    const double dist = (T.translation() - T_pred.translation()).norm();
    const double angle = std::acos(std::clamp(T.rotation().col(2).dot(axis), -1.0, 1.0));
    if (dist <= lo.max_distance && angle <= lo.max_angle_deg * kDeg) cand.emplace_back(dist, i);
  }
  std::sort(cand.begin(), cand.end());
  if (static_cast<int>(cand.size()) > lo.candidates) cand.resize(static_cast<std::size_t>(lo.candidates));
  const bool log = spdlog::should_log(spdlog::level::debug);  // its strings are built only when shown
  for (const auto& [dist, i] : cand) {
    const Keyframe& kd = kfs[i];
    ++stats.loop_attempts;
    const OdometryEstimate e = verify(kd, cur, g, tracker);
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
        SlamStats::LoopRecord rec{k, static_cast<int>(i)};
        if (const auto gt = motion_error_vs_gt(e.T_prev_cur, kd.T_world_cam_gt, T_gt))
          rec.error_m = gt->first, rec.error_deg = gt->second;
        stats.proximity_loops.push_back(rec);
      }
    }
    if (!log) continue;
    std::string what;
    if (!e.ok)
      what = odometry_failure(e);
    else if (e.inliers < lo.min_inliers)
      what = fmt::format("{} inliers", e.inliers);
    else if (taken)
      what = fmt::format("added ({} inliers, {:.3f} m / {:.1f} deg from the prediction)", e.inliers, dt, dr / kDeg);
    else
      what = fmt::format("{:.3f} m / {:.1f} deg from the prediction", dt, dr / kDeg);
    if (e.ok)  // judges the loop odometry apart from the graph
      if (const auto gt = motion_error_vs_gt(e.T_prev_cur, kd.T_world_cam_gt, T_gt))
        what += fmt::format(", vs gt {:.3f} m / {:.1f} deg", gt->first, gt->second);
    spdlog::debug("kf {} loop candidate kf {} ({:.2f} m): {}", k, i, dist, what);
  }
}

}  // namespace popslam
