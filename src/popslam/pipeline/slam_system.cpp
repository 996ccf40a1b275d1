#include "popslam/pipeline/slam_system.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <unordered_map>
#include <opencv2/imgproc.hpp>

#include "popslam/core/error.h"
#include "popslam/direct/feature_matching.h"
#include "popslam/mapping/object_top.h"
#include "popslam/pipeline/map_depth.h"
#include "popslam/popup/plane_render.h"
#include "popslam/popup/popup.h"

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

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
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

double measurement_range(const PoppedPlane& p, const SE3& T_world_cam, double full_height) {
  if (p.label != PlaneLabel::kWall || p.polygon_world.size() < 2) return p.distance_to_camera;
  const Eigen::Vector3d c = 0.5 * (p.polygon_world[0] + p.polygon_world[1]) + Eigen::Vector3d(0, 0, 0.5 * full_height);
  const double range = (c - T_world_cam.translation()).norm();
  return std::isfinite(range) ? std::max(range, p.distance_to_camera) : p.distance_to_camera;
}

bool wall_too_oblique(const Camera& cam, const PoppedPlane& p, const SE3& T_world_cam, double min_view_angle_deg) {
  if (p.label != PlaneLabel::kWall || min_view_angle_deg <= 0) return false;
  const auto P0 = back_project_to_ground(cam, T_world_cam, p.ground_edge.p0);
  const auto P1 = back_project_to_ground(cam, T_world_cam, p.ground_edge.p1);
  if (!P0 || !P1) return true;
  // Nearest point of the 3D ground edge to the camera centre.
  const Eigen::Vector3d C = T_world_cam.translation(), e = *P1 - *P0;
  const double s = e.squaredNorm() > 0 ? std::clamp((C - *P0).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
  const double range = (*P0 + s * e - C).norm();
  if (!(range > 0)) return true;
  return p.distance_to_camera / range < std::sin(min_view_angle_deg * M_PI / 180.0);
}

namespace {

bool finite_pose(const SE3& T) {
  for (int i = 0; i < 7; ++i)
    if (!std::isfinite(T.data()[i])) return false;
  return true;
}

// A sampled pop-up pixel of a keyframe, kept for the dense model.
struct PixelSample {
  std::uint16_t u, v;
  std::int32_t landmark;
  std::uint8_t b, g, r;
};

struct KeyframeData {
  PoseId pose = -1;
  double stamp = 0;
  std::string stem;
  std::vector<PoppedPlane> planes;  // measurements sent to the graph
  std::vector<int> landmark;        // per plane
  std::vector<FactorId> factor;     // per plane, -1 = no plane factor (wall by edge only)
  std::vector<PixelSample> pixels;
  FeatureFrame features;            // plane = index into planes (odometry = features)
  cv::Mat gray;                     // photometric_fallback: the image (newest keyframe only)
  std::optional<SE3> T_odom_cam;    // odometry = file
  KeyframeSupport support;          // landmark id per pixel of its pop-up
  std::optional<SE3> T_world_cam_gt;  // for SlamStats::motion_error_vs_gt
  bool odometry = false;            // its motion from the previous keyframe came from an odometry (not the motion model)
  FactorId vp_prior = -1;           // its vanishing-point rotation prior (-1: none)
  Eigen::Matrix3d vp_R = Eigen::Matrix3d::Identity();  // that prior's R_world_cam
};

}  // namespace

void MotionOptions::check() const {
  auto pos = [](double x) { return std::isfinite(x) && x > 0; };
  if (!pos(sigma_translation) || !pos(first_motion_sigma_translation) || !pos(sigma_rotation_deg) ||
      !pos(first_pose_sigma_translation) || !pos(first_pose_sigma_rotation_deg) || !pos(ground_prior_sigma_deg) ||
      !pos(ground_prior_sigma_offset))
    throw Error("motion options: every sigma must be > 0");
  if (!(damping >= 0 && damping <= 1)) throw Error("motion options: damping must be in [0, 1]");
  if (!(height_prior_sigma >= 0 && std::isfinite(height_prior_sigma)))
    throw Error("motion options: height_prior_sigma must be >= 0");
}

void SlamOptions::check() const {
  if (init != "gt" && init != "vp") throw Error("slam options: init must be gt or vp, not '" + init + "'");
  if (!(camera_height > 0 && std::isfinite(camera_height))) throw Error("slam options: camera_height must be > 0");
  if (keyframe_every < 1) throw Error("slam options: keyframe_every must be >= 1");
  if (batch_every < 1) throw Error("slam options: batch_every must be >= 1");
  if (final_iterations < 1) throw Error("slam options: final_iterations must be >= 1");
  if (cloud_step < 1) throw Error("slam options: cloud_step must be >= 1");
  if (!(vp_attitude_sigma_deg >= 0)) throw Error("slam options: vp_attitude_sigma_deg must be >= 0");
  if (!(min_wall_view_angle_deg >= 0 && min_wall_view_angle_deg < 90))
    throw Error("slam options: min_wall_view_angle_deg must be in [0, 90)");
  if (!(vp_gate_deg > 0)) throw Error("slam options: vp_gate_deg must be > 0");
  if (!(vp_rotation_sigma_deg >= 0)) throw Error("slam options: vp_rotation_sigma_deg must be >= 0");
  if (!(vp_rotation_agree_deg > 0 && vp_rotation_agree_deg < 45))
    throw Error("slam options: vp_rotation_agree_deg must be in (0, 45)");
  if (!(vp_rotation_gate_deg > 0 && vp_rotation_gate_deg < 45))
    throw Error("slam options: vp_rotation_gate_deg must be in (0, 45)");
  if (vp_rotation_min_horizontal < 0) throw Error("slam options: vp_rotation_min_horizontal must be >= 0");
  if (vp_rotation_far_min_segments < 0) throw Error("slam options: vp_rotation_far_min_segments must be >= 0");
  if (odometry != "features" && odometry != "constant_velocity" && odometry != "file")
    throw Error("slam options: odometry must be features, constant_velocity or file, not '" + odometry + "'");
  if (!(odometry_file_sigma_translation > 0) || !(odometry_file_sigma_rotation_deg > 0))
    throw Error("slam options: the odometry_file sigmas must be > 0");
  if (!(top_edge_agree > 0 && std::isfinite(top_edge_agree))) throw Error("slam options: top_edge_agree must be > 0");
  features.check();
  photometric.check();
  if (backward_rotation_min_inliers < 0) throw Error("slam options: backward_rotation_min_inliers must be >= 0");
  if (odometry_skip_keyframes < 0 || odometry_skip_keyframes > 5)
    throw Error("slam options: odometry_skip_keyframes must be in [0, 5]");
  if (loop_candidates < 1 || loop_min_inliers < 1)
    throw Error("slam options: loop_candidates and loop_min_inliers must be >= 1");
  if (!(loop_ratio > 0 && loop_ratio <= 1)) throw Error("slam options: loop_ratio must be in (0, 1]");
  if (!(loop_max_distance > 0 && std::isfinite(loop_max_distance)) ||
      !(loop_max_correction > 0 && std::isfinite(loop_max_correction)) ||
      !(loop_min_path >= 0 && std::isfinite(loop_min_path)) || !(loop_max_angle_deg > 0 && loop_max_angle_deg <= 180))
    throw Error(
        "slam options: loop_max_distance and loop_max_correction must be > 0, loop_min_path >= 0, loop_max_angle_deg in "
        "(0, 180]");
  if (odometry_depth != "keyframe" && odometry_depth != "landmarks")
    throw Error("slam options: odometry_depth must be keyframe or landmarks, not '" + odometry_depth + "'");
  if (!(photometric_max_rotation_change_deg > 0) || !(photometric_sigma_translation > 0) || !(photometric_sigma_rotation_deg > 0))
    throw Error("slam options: photometric_max_rotation_change_deg and the photometric sigmas must be > 0");
  if (wall_factor != "plane" && wall_factor != "edge" && wall_factor != "both")
    throw Error("slam options: wall_factor must be plane, edge or both, not '" + wall_factor + "'");
  if (!(edge_sigma_px > 0) || !(wall_vertical_sigma_deg > 0))
    throw Error("slam options: edge_sigma_px and wall_vertical_sigma_deg must be > 0");
  manhattan.check();
  if (depth_output != "keyframe" && depth_output != "map")
    throw Error("slam options: depth_output must be keyframe or map, not '" + depth_output + "'");
  if (cloud_color != "label" && cloud_color != "plane" && cloud_color != "image")
    throw Error("slam options: cloud_color must be label, plane or image");
  segment.check();
  lines.check();
  edges.check();
  popup.check();
  association.check();
  backend.check();
  plane_noise.check();
  motion.check();
}

struct SlamSystem::Impl {
  Camera cam;
  SlamOptions opt;
  PlaneErrorModel error_model;
  PlaneGraph graph;
  std::unique_ptr<GroundSegmenter> segmenter;
  PopupOptions popup_opt;  // opt.popup without the Manhattan snapping (see step 3 of process)
  LandmarkMap map;
  std::vector<PlaneId> graph_plane;  // per landmark id
  // World-from-Manhattan rotation (vp_rotation_sigma_deg > 0): first from
  // the first keyframe's vanishing points and its initial pose, then the
  // mean over the keyframes that used it (update_manhattan_frame). When the
  // first keyframe has no usable estimate the option stays inactive.
  std::optional<Eigen::Matrix3d> R_world_manhattan;

  // Camera rotation from the Manhattan frame: R_wm Rz(i 90 deg) R_mc, the
  // candidate i closest to the prediction. nullopt without a usable estimate.
  std::optional<Eigen::Matrix3d> vp_rotation(const VanishingPointResult& vp, const Eigen::Matrix3d& R_pred, bool first,
                                             double gate_deg) {
    if (!vp.ok) return std::nullopt;
    const std::array<int, 3> per_axis = segments_per_axis(vp);
    const int horizontal = per_axis[0] + per_axis[1];
    if (horizontal < opt.vp_rotation_min_horizontal) return std::nullopt;
    const Eigen::Matrix3d R_mc = vp.R_world_cam;
    if (!R_world_manhattan) {
      if (first) R_world_manhattan = manhattan_first = level(R_pred * R_mc.transpose());
      return std::nullopt;
    }
    double best = 1e9;
    Eigen::Matrix3d R_best;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Matrix3d Rz = Eigen::AngleAxisd(i * M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_mc;
      const Eigen::Matrix3d R = *R_world_manhattan * Rz;
      const double ang = rotation_angle_between(R_pred, R);
      if (ang < best) {
        best = ang;
        R_best = R;
      }
    }
    if (best > gate_deg * kDeg) return std::nullopt;
    return R_best;
  }
  // Keyframes whose vanishing-point rotation was used, with its Rz(i) R_mc:
  // each gives a sample R_wc R_mc^T Rz(i)^T of the Manhattan frame.
  std::vector<std::pair<PoseId, Eigen::Matrix3d>> manhattan_samples;
  // The Manhattan frame in the world as the chordal mean of the samples at
  // the current pose estimates: the first keyframe's vanishing-point error
  // (1-3 deg on TUM) is averaged out instead of biasing every later rotation.
  void update_manhattan_frame() {
    if (manhattan_samples.empty() || !manhattan_first) return;
    Eigen::Matrix3d S = *manhattan_first;  // the first keyframe's sample
    for (const auto& [pose, Rz] : manhattan_samples) S += graph.pose(pose).rotation() * Rz.transpose();
    if (opt.manhattan_vertical_is_world_up) {
      R_world_manhattan = level(S);
      return;
    }
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
    if (R.determinant() < 0) {
      Eigen::Matrix3d U = svd.matrixU();
      U.col(2) *= -1;
      R = U * svd.matrixV().transpose();
    }
    if (R.allFinite()) R_world_manhattan = R;
  }
  std::optional<Eigen::Matrix3d> manhattan_first;
  // Top edges of landmarks without a top yet, waiting for a second keyframe
  // that agrees (top_edge_confirm).
  struct PendingTop {
    PoseId pose;
    Eigen::Vector2d a, b;
    double top;
  };
  std::map<PlaneId, std::vector<PendingTop>> pending_tops;
  // The objects' tops at the estimate before this keyframe's odometry
  // (odometry_object_tops): every odometry of the keyframe uses them.
  std::vector<ObjectTop> odometry_tops;
  // The rotation about the world z nearest (chordal) to M, when
  // manhattan_vertical_is_world_up: Rz(psi) maximising trace(Rz^T M).
  // Without it the frame's vertical is the first keyframe's vanishing
  // point, and the rotation prior holds every camera to that image's tilt
  // error: the poses pulled to it keep the mean there (TUM cabinet: the
  // whole trajectory 1.4 deg off the floor normal).
  Eigen::Matrix3d level(const Eigen::Matrix3d& M) const {
    if (!opt.manhattan_vertical_is_world_up) return M;
    const double psi = std::atan2(M(1, 0) - M(0, 1), M(0, 0) + M(1, 1));
    return Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }

  std::vector<KeyframeData> kfs;
  SlamStats stats;
  // photometric_fallback: buffers reused from keyframe to keyframe.
  PhotometricAligner aligner;
  bool finished = false;

  Impl(const Camera& c, SlamOptions o)
      : cam(c), opt(std::move(o)), error_model(parse_plane_error_model(opt.backend.plane_error)), graph(opt.backend),
        segmenter(make_ground_segmenter(opt.segment)),
        popup_opt(opt.popup) {
    popup_opt.snap_walls_to_manhattan = false;
  }

  // The noise grows with how far the plane's image support is from the camera
  // (Sec. IV-B), i.e. the range to its polygon, not the perpendicular
  // camera-plane distance: a wall seen obliquely is near the camera's plane
  // but its ground edge is metres away (the perpendicular distance gave such
  // walls the information of a wall at 0.5 m and they dragged the yaw).
  // Walls cut at an object's top keep the full-height range: the plane comes
  // from the same foot edge.
  Eigen::Matrix3d sqrt_info(const PoppedPlane& p, const SE3& T) const {
    return plane_sqrt_information(p.plane_cam, std::max(measurement_range(p, T, opt.popup.full_wall_height()), 1e-3),
                                  opt.plane_noise, error_model);
  }

  struct UpDirection {
    Eigen::Vector3d up_cam;  // unit world up in the camera frame
    int inliers = 0;
  };
  // World up from the Manhattan vanishing points (popup/). Measured vs the
  // former vertical-VP-only estimator (median / 90th percentile error vs GT,
  // frames with an estimate): TUM cabinet 0.48 / 2.1 deg on 57 of 58 frames
  // (vertical only: 0.49 / 2.5 deg on 25), ICL kt3 0.17 / 0.30 deg (0.38 /
  // 0.73), so the one estimator serves both init = vp and the attitude prior.
  static std::optional<UpDirection> up_direction(const VanishingPointResult& r) {
    if (!r.ok) return std::nullopt;
    return UpDirection{r.R_world_cam.row(2).transpose().normalized(), r.inliers};
  }

  SE3 initial_pose(const FrameInput& f, const VanishingPointResult& vp) {
    if (opt.init == "gt") {
      if (!f.T_world_cam_gt) throw Error("init = gt needs a ground-truth pose for the first keyframe (" + f.stem + ")");
      stats.init = "gt";
      return *f.T_world_cam_gt;
    }
    if (const auto up = up_direction(vp)) {
      stats.init = "vp";
      spdlog::info("init from the vertical vanishing point ({} segments), camera height {} m", up->inliers,
                   opt.camera_height);
      return pose_from_up(up->up_cam, opt.camera_height);
    }
    stats.init = "level";
    spdlog::warn("too few vertical lines for a vanishing point: starting from a level camera at {} m",
                 opt.camera_height);
    return pose_from_up(Eigen::Vector3d(0, -1, 0), opt.camera_height);
  }

  SE3 predict(int k) const {
    if (k == 1) return graph.pose(kfs[0].pose);
    const SE3 T1 = graph.pose(kfs[static_cast<std::size_t>(k - 1)].pose);
    const SE3 T2 = graph.pose(kfs[static_cast<std::size_t>(k - 2)].pose);
    const SE3 T = T1 * motion(T2, T1);
    if (opt.motion.attitude_velocity) return T;
    // Roll and pitch of a hand-held or walking camera oscillate about level:
    // extrapolating their rate doubles every tilt error or jitter (synthetic
    // walk: 1-1.5 deg jitter became 2-8 deg prediction errors). Keep the last
    // pose's up direction and the predicted heading and translation.
    return with_up_of(T, T1);
  }
  // T with the camera-frame up direction of U (smallest rotation of T's
  // orientation; its heading and translation are kept).
  static SE3 with_up_of(const SE3& T, const SE3& U) {
    const Eigen::Vector3d u = T.rotation().transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d target = U.rotation().transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Matrix3d Qt = Eigen::Quaterniond::FromTwoVectors(u, target).toRotationMatrix();
    return SE3(Eigen::Matrix3d(T.rotation() * Qt.transpose()), Eigen::Vector3d(T.translation()));
  }
  // Last keyframe motion, damped: exp(damping * log(T2^-1 T1)).
  SE3 motion(const SE3& T2, const SE3& T1) const {
    const SE3 d = T2.inverse() * T1;
    if (opt.motion.damping == 1.0) return d;
    return SE3::exp(opt.motion.damping * d.log());
  }

  // Re-pop-up every stored measurement at the current pose estimates
  // (Sec. IV-B) and update the factors.
  void re_pop_all() {
    for (KeyframeData& kf : kfs) {
      if (kf.planes.empty()) continue;
      const SE3 T = graph.pose(kf.pose);
      std::vector<PoppedPlane> fresh = re_pop_up(kf.planes, cam, T, opt.popup);
      for (std::size_t i = 0; i < fresh.size(); ++i) {
        const PoppedPlane& p = fresh[i];
        // A wall that cannot be re-popped keeps its last good measurement.
        if (!p.good || !p.plane_cam.coeffs().allFinite()) continue;
        kf.planes[i] = p;
        if (kf.factor[i] >= 0) graph.set_plane_measurement(kf.factor[i], p.plane_cam, sqrt_info(p, T));
      }
    }
  }

  void pull_planes() {
    for (std::size_t id = 0; id < graph_plane.size(); ++id) {
      const Plane& p = graph.plane(graph_plane[id]);
      if (!p.coeffs().allFinite()) {
        ++stats.degenerate_landmarks;
        continue;
      }
      map.set_plane(static_cast<int>(id), p);
    }
  }

  // The newest keyframe's odometry matches the other way round
  // (backward_rotation_min_inliers): the previous keyframe's features PnP-ed
  // on the newest keyframe's pop-up, re-popped at its optimised pose. Where
  // that consensus is strong and puts the previous keyframe's rotation
  // farther than vp_rotation_agree_deg from its estimate, the previous pose
  // was popped up at a wrong attitude (its depth, and so the forward PnP,
  // share the error; this pop-up does not): a rotation-only factor between
  // the two. Its translation rests on the newest pose, which then usually
  // has only the motion model (TUM cabinet every 2nd frame from frame 2:
  // 481 inliers, 3.1 deg but 0.23 m off the GT motion).
  void add_backward_rotation(const std::vector<cv::DMatch>& matches) {
    const KeyframeData& cur = kfs.back();
    const KeyframeData& prev = kfs[kfs.size() - 2];
    // An odometry to the previous keyframe held its attitude to its
    // predecessor's (and the vanishing points agreed, or it was refused).
    if (prev.odometry || cur.planes.empty() || cur.features.keypoints.empty() || prev.features.keypoints.empty()) return;
    std::vector<Plane> planes_cam;
    for (const PoppedPlane& p : cur.planes) planes_cam.push_back(p.plane_cam);
    std::vector<cv::DMatch> reversed;
    reversed.reserve(matches.size());
    for (const cv::DMatch& d : matches) reversed.emplace_back(d.trainIdx, d.queryIdx, d.distance);
    const OdometryEstimate e = estimate_odometry(cam, cur.features, plane_depths(cam, cur.features, planes_cam),
                                                 prev.features, reversed, opt.features);  // its T_prev_cur is T_cur_prev
    if (!e.ok || e.inliers < opt.backward_rotation_min_inliers) return;
    const Eigen::Matrix3d R_prev = (graph.pose(cur.pose) * e.T_prev_cur).rotation();
    const double off = rotation_angle_between(R_prev, graph.pose(prev.pose).rotation());
    if (off <= opt.vp_rotation_agree_deg * kDeg) return;
    Matrix6d L = e.sqrt_info;
    L.topRows<3>().setZero();
    graph.add_odometry(cur.pose, prev.pose, e.T_prev_cur, L);
    ++stats.backward_rotation_factors;
    // Its own vanishing-point rotation held the wrong attitude (TUM cabinet
    // keyframe 20: 9.3 deg off, at 1 deg it kept the pose 4.7 deg off).
    const bool drop_vp = opt.backward_rotation_drops_vp && prev.vp_prior >= 0 &&
                         rotation_angle_between(R_prev, prev.vp_R) > opt.vp_rotation_agree_deg * kDeg;
    if (drop_vp) {
      graph.remove_pose_prior(prev.vp_prior);
      ++stats.backward_rotation_vp_dropped;
    }
    if (spdlog::should_log(spdlog::level::debug)) {
      std::string gt;
      if (cur.T_world_cam_gt && prev.T_world_cam_gt) {
        const SE3 G = cur.T_world_cam_gt->inverse() * *prev.T_world_cam_gt;
        gt = fmt::format(", {:.2f} deg from the gt motion",
                         rotation_angle_between(e.T_prev_cur.rotation(), G.rotation()) / kDeg);
      }
      spdlog::debug("kf {} backward PnP: {} inliers, the previous keyframe {:.1f} deg from its estimate{}: rotation factor{}",
                    kfs.size() - 1, e.inliers, off / kDeg, gt, drop_vp ? ", its vp rotation dropped" : "");
    }
  }

  // The landmark map with its extents rebuilt from the keyframes' re-popped
  // polygons at the current poses (the first observations used predicted
  // poses), for the landmarks want[id] (all when want is null; the others
  // keep no polygon). Same ids as map.
  LandmarkMap rebuilt_extents(const std::vector<char>* want) const {
    LandmarkMap fresh;
    std::vector<std::vector<std::vector<Eigen::Vector3d>>> polys(map.size());
    std::vector<std::vector<int>> seen(map.size());
    for (std::size_t k = 0; k < kfs.size(); ++k) {
      for (std::size_t i = 0; i < kfs[k].planes.size(); ++i) {
        const auto id = static_cast<std::size_t>(kfs[k].landmark[i]);
        if (want && !(*want)[id]) continue;
        std::vector<Eigen::Vector3d> poly;
        for (const auto& X : kfs[k].planes[i].polygon_world) poly.push_back(project_onto(map.at(static_cast<int>(id)).plane_world, X));
        polys[id].push_back(std::move(poly));
        seen[id].push_back(static_cast<int>(k));
      }
    }
    for (std::size_t id = 0; id < map.size(); ++id) {
      const Landmark& L = map.at(static_cast<int>(id));
      const auto empty = std::vector<Eigen::Vector3d>{};
      const int nid = fresh.add(L.label, L.plane_world, polys[id].empty() ? empty : polys[id][0],
                                seen[id].empty() ? L.first_seen : seen[id][0]);
      for (std::size_t j = 1; j < polys[id].size(); ++j) fresh.observe(nid, polys[id][j], seen[id][j]);
      if (polys[id].empty()) fresh.set_plane(nid, L.plane_world);
    }
    // Keep the first-observation normal sign of the original map.
    for (std::size_t id = 0; id < map.size(); ++id) fresh.set_plane(static_cast<int>(id), map.at(static_cast<int>(id)).plane_world);
    return fresh;
  }
  void rebuild_extents() { map = rebuilt_extents(nullptr); }

  // The planes a keyframe's features lie on, in its camera at its current
  // estimate: its own re-popped measurements, or the landmarks they were
  // associated with (several keyframes' estimate).
  std::vector<Plane> planes_cam(const KeyframeData& kd) const {
    std::vector<Plane> out;
    const SE3& T_world_kd = graph.pose(kd.pose);
    for (std::size_t i = 0; i < kd.planes.size(); ++i) {
      const int lm = i < kd.landmark.size() ? kd.landmark[i] : -1;
      if (opt.odometry_depth == "landmarks" && lm >= 0 && map.at(lm).plane_world.coeffs().allFinite())
        out.push_back(map.at(lm).plane_world.transformed_to(T_world_kd));
      else
        out.push_back(kd.planes[i].plane_cam);
    }
    return out;
  }

  // The map's landmarks with each face's estimated top height and, with
  // groups, the top variable it shares: what object_tops() needs.
  std::vector<Landmark> landmarks_with_tops(bool groups) const {
    std::vector<Landmark> out = map.landmarks();
    for (Landmark& L : out)
      if (L.label == PlaneLabel::kWall && static_cast<std::size_t>(L.id) < graph_plane.size())
        if (const auto top = graph.top_height(graph_plane[static_cast<std::size_t>(L.id)]); top && std::isfinite(*top)) {
          L.top_height = *top;
          if (groups) L.top_group = graph.top_group(graph_plane[static_cast<std::size_t>(L.id)]);
        }
    return out;
  }

  // The objects' tops at the current estimate. The map's face extents are
  // hulls of every observation at the poses of its time and over-grow as the
  // poses drift (object_tops then refuses the object); those of the faces
  // with a top are rebuilt from the keyframes' re-popped polygons, as the
  // outputs' are (rebuild_extents).
  std::vector<ObjectTop> current_object_tops() const {
    std::vector<Landmark> L = landmarks_with_tops(true);
    std::vector<char> faces(L.size(), 0);
    for (std::size_t id = 0; id < L.size(); ++id) faces[id] = L[id].top_group >= 0;
    if (std::find(faces.begin(), faces.end(), 1) == faces.end()) return {};
    const LandmarkMap fresh = rebuilt_extents(&faces);
    for (std::size_t id = 0; id < L.size(); ++id)
      if (faces[id]) L[id].polygon_world = fresh.at(static_cast<int>(id)).polygon_world;
    return object_tops(L);
  }

  // Depth per feature of a keyframe for the odometry: from the planes it
  // lies on (planes_cam); with odometry_object_tops a floor feature on a
  // mapped object's top takes the top's depth (floor_depth_onto_tops).
  std::vector<double> feature_depths(const KeyframeData& kd) const {
    std::vector<double> d = plane_depths(cam, kd.features, planes_cam(kd));
    if (odometry_tops.empty()) return d;
    std::vector<char> on_floor(d.size(), 0);
    for (std::size_t i = 0; i < d.size(); ++i) {
      const int p = kd.features.plane[i];
      on_floor[i] = p >= 0 && static_cast<std::size_t>(p) < kd.planes.size() &&
                    kd.planes[static_cast<std::size_t>(p)].label == PlaneLabel::kGround;
    }
    floor_depth_onto_tops(cam, graph.pose(kd.pose), odometry_tops, kd.features, on_floor, d);
    return d;
  }

  // Loop closure by proximity (loop_closure): the older keyframes nearest to
  // the predicted pose (centre within loop_max_distance, optical axes within
  // loop_max_angle_deg, at least loop_min_path back along the path) are matched
  // like the previous keyframe (ratio test loop_ratio); an estimate with loop_min_inliers that
  // agrees with the prediction (within loop_max_correction of the path
  // since the candidate: the drift grows with it, a far estimate is a wrong
  // consensus) becomes an odometry factor from that keyframe. Returns the
  // number of factors added.
  int close_loops(int k, const FeatureFrame& cur, PoseId cur_pose, const SE3& T_pred, const std::optional<SE3>& T_gt) {
    if (!opt.loop_closure || cur.keypoints.empty() || kfs.empty()) return 0;
    std::vector<std::pair<double, std::size_t>> cand;  // (distance, keyframe index)
    const Eigen::Vector3d axis = T_pred.rotation().col(2);
    // Path length from keyframe i to the prediction, at the current estimates.
    std::vector<double> path(kfs.size(), 0.0);
    double along = (T_pred.translation() - graph.pose(kfs.back().pose).translation()).norm();
    for (std::size_t i = kfs.size(); i-- > 0;) {
      path[i] = along;
      if (i > 0) along += (graph.pose(kfs[i].pose).translation() - graph.pose(kfs[i - 1].pose).translation()).norm();
    }
    for (std::size_t i = 0; i < kfs.size(); ++i) {
      const KeyframeData& kd = kfs[i];
      if (kd.features.keypoints.empty() || path[i] < opt.loop_min_path) continue;
      const SE3& T = graph.pose(kd.pose);
      const double dist = (T.translation() - T_pred.translation()).norm();
      const double angle = std::acos(std::clamp(T.rotation().col(2).dot(axis), -1.0, 1.0));
      if (dist <= opt.loop_max_distance && angle <= opt.loop_max_angle_deg * kDeg) cand.emplace_back(dist, i);
    }
    std::sort(cand.begin(), cand.end());
    if (static_cast<int>(cand.size()) > opt.loop_candidates) cand.resize(static_cast<std::size_t>(opt.loop_candidates));
    FeatureOdometryOptions fo = opt.features;
    fo.ratio = opt.loop_ratio;
    const bool log = spdlog::should_log(spdlog::level::debug);  // its strings are built only when shown
    int added = 0;
    for (const auto& [dist, i] : cand) {
      const KeyframeData& kd = kfs[i];
      ++stats.loop_attempts;
      const OdometryEstimate e =
          estimate_odometry(cam, kd.features, feature_depths(kd), cur, fo);
      double dt = 0, dr = 0;
      bool taken = false;
      if (e.ok) {
        const SE3 T_loop = graph.pose(kd.pose) * e.T_prev_cur;
        dt = (T_loop.translation() - T_pred.translation()).norm();
        dr = rotation_angle_between(T_loop.rotation(), T_pred.rotation());
        taken = e.inliers >= opt.loop_min_inliers && dt <= opt.loop_max_correction * path[i] &&
                dr <= opt.vp_rotation_agree_deg * kDeg;
        if (taken) {
          graph.add_odometry(kd.pose, cur_pose, e.T_prev_cur, e.sqrt_info);
          ++stats.loop_closures;
          ++added;
        }
      }
      if (!log) continue;
      std::string what;
      if (!e.ok)
        what = fmt::format("{} ({} matches, {} with depth, {} RANSAC inliers)", e.failure, e.matches, e.with_depth,
                           e.ransac_inliers);
      else if (e.inliers < opt.loop_min_inliers)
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
    return added;
  }

  void solve(bool batch, KeyframeResult* r) {
    const SolveSummary s = batch ? graph.optimize_batch() : graph.optimize_incremental();
    if (!s.ok) {
      ++stats.rejected_solves;
      spdlog::warn("optimisation rejected ({}); keeping the previous estimate", s.message);
    }
    (void)r;
  }
};

SlamSystem::SlamSystem(const Camera& cam, SlamOptions opt) {
  cam.check("slam camera");
  if (!cam.is_standard()) throw Error("SlamSystem needs a standard camera (fy > 0, no distortion)");
  opt.check();
  impl_ = std::make_unique<Impl>(cam, std::move(opt));
  if (impl_->opt.odometry == "features") impl_->stats.match_kernel = automatic_match_kernel();
}

SlamSystem::~SlamSystem() = default;

KeyframeResult SlamSystem::process(const FrameInput& f) {
  Impl& m = *impl_;
  if (m.finished) throw Error("SlamSystem::process after finish()");
  const auto t_total = std::chrono::steady_clock::now();
  KeyframeResult r;
  r.keyframe = static_cast<int>(m.kfs.size());
  r.timestamp = f.timestamp;
  const int k = r.keyframe;

  // The colour image (a grey one is expanded) and its grey version, made
  // once for the line detector and the features.
  cv::Mat bgr = f.rgb, gray;
  if (!bgr.empty()) {
    if (bgr.type() == CV_8UC1) {
      gray = bgr;
      cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
    } else if (bgr.type() == CV_8UC3) {
      cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    } else {
      throw Error("SlamSystem::process: frame " + f.stem + ": the image must be 8-bit BGR or grey");
    }
  }

  // Lines first: the vanishing-point start needs them before the pose.
  auto t0 = std::chrono::steady_clock::now();
  const LineSegments lines = gray.empty() ? LineSegments{} : detect_lines(gray, m.opt.lines);
  // The Manhattan frame of this image, once: start (init = vp), attitude
  // and rotation priors. After the first keyframe it is found once the
  // prediction is known, whose up picks the vertical axis.
  VanishingPointResult vp;
  const bool vp_after_prediction = m.opt.vp_up_from_prediction && k > 0;
  if (!lines.empty() && !vp_after_prediction) vp = estimate_manhattan_rotation(m.cam, lines, m.opt.manhattan);
  r.ms_lines_edges = ms_since(t0);

  // Pose prediction: feature odometry, else constant velocity.
  t0 = std::chrono::steady_clock::now();
  FeatureFrame features;
  std::optional<OdometryEstimate> odo;
  std::vector<cv::DMatch> matches;  // previous keyframe -> this one (odometry and rotation arbitration)
  std::string odo_rejection;        // why a feature odometry estimate was not used
  std::string odo_source;           // features | file | photometric, when odo is set
  bool odo_map_depth = false;       // odo rests on depth from the map (odometry_map_depth_fallback)
  std::vector<std::pair<PoseId, OdometryEstimate>> odo_skip;  // from keyframes before the previous one (odometry_skip_keyframes)
  if (m.opt.odometry == "features" && !gray.empty()) {
    features = extract_features(gray, m.opt.features);
    if (m.opt.odometry_object_tops && k > 0) m.odometry_tops = m.current_object_tops();
    if (k > 0) {
      const KeyframeData& prev = m.kfs.back();
      const SE3& T_world_prev = m.graph.pose(prev.pose);
      matches = match_features(prev.features, features, m.opt.features);
      std::vector<double> prev_depth = m.feature_depths(prev);
      OdometryEstimate e = estimate_odometry(m.cam, prev.features, prev_depth, features, matches, m.opt.features);
      if (!e.ok && e.with_depth < m.opt.features.min_inliers && m.opt.odometry_map_depth_fallback) {
        // The previous keyframe's own pop-up covers too few of the matches
        // (the floor left the view, no wall popped): its other features get
        // depth from the map's landmarks at its pose, and the estimate is
        // tried again. Not where its own depth was enough but the consensus
        // was not: on TUM cabinet (every keyframe) those retries took four
        // estimates 2-11 cm off and the ATE went 1.4 -> 1.9 %.
        const int added = fill_depth_from_map(m.cam, T_world_prev, renderable_planes(m.map.landmarks()), prev.features,
                                              m.opt.popup.max_depth, m.opt.popup.near_clip, prev_depth);
        if (added > 0) {
          const std::string own_failure = e.failure;
          e = estimate_odometry(m.cam, prev.features, prev_depth, features, matches, m.opt.features);
          spdlog::debug("kf {} odometry on the keyframe's own depth failed ({}): {} more features with depth from the map", k,
                        own_failure, added);
          odo_map_depth = e.ok;
        }
      }
      r.odometry_inliers = e.inliers;
      if (spdlog::should_log(spdlog::level::debug))  // its strings are built only when shown
        spdlog::debug("kf {} odometry: {} matches, {} with depth, {} inliers{}, rms {:.2f} px{}{}", k, e.matches,
                      e.with_depth, e.ok ? e.inliers : e.ransac_inliers,
                      e.guided_matches > 0 ? fmt::format(" ({} of {} matches by projection, {})", e.guided ? e.inliers : 0,
                                                         e.guided_matches, e.guided ? "taken" : "not taken")
                                           : std::string(),
                      e.rms_px, e.ok ? "" : " (motion model: ", e.ok ? "" : e.failure + ")");
      for (int j = 2; j <= m.opt.odometry_skip_keyframes + 1 && j <= static_cast<int>(m.kfs.size()); ++j) {
        const KeyframeData& pp = m.kfs[m.kfs.size() - static_cast<std::size_t>(j)];
        if (pp.features.keypoints.empty()) continue;
        const OdometryEstimate e2 = estimate_odometry(m.cam, pp.features, m.feature_depths(pp),
                                                      features, m.opt.features);
        if (e2.ok) odo_skip.emplace_back(pp.pose, e2);
        if (spdlog::should_log(spdlog::level::debug))  // as above: its string is built only when shown
          spdlog::debug("kf {} odometry from {} keyframes back: {} matches, {} with depth, {}", k, j, e2.matches,
                        e2.with_depth, e2.ok ? std::to_string(e2.inliers) + " inliers" : e2.failure);
      }
      if (e.ok) {
        odo = e;
        odo_source = "features";
      } else {
        odo_rejection = e.failure;
      }
    }
  }
  if (m.opt.odometry == "file" && k > 0 && f.T_odom_cam && m.kfs.back().T_odom_cam) {
    // Relative motions do not depend on the odometry's world frame.
    OdometryEstimate e;
    e.ok = true;
    e.T_prev_cur = m.kfs.back().T_odom_cam->inverse() * *f.T_odom_cam;
    e.sqrt_info = pose_sqrt_information(Eigen::Vector3d::Constant(m.opt.odometry_file_sigma_translation),
                                        Eigen::Vector3d::Constant(m.opt.odometry_file_sigma_rotation_deg * kDeg));
    if (finite_pose(e.T_prev_cur)) {
      odo = e;
      odo_source = "file";
    }
  }
  r.odometry_ok = odo.has_value();
  r.ms_odometry = ms_since(t0);
  SE3 T_pred = k == 0 ? m.initial_pose(f, vp)
               : odo  ? m.graph.pose(m.kfs.back().pose) * odo->T_prev_cur
                      : m.predict(k);
  if (!finite_pose(T_pred)) T_pred = k == 0 ? SE3() : m.graph.pose(m.kfs.back().pose);
  if (!lines.empty() && vp_after_prediction) {
    const auto t_vp = std::chrono::steady_clock::now();
    vp = estimate_manhattan_rotation(m.cam, lines, m.opt.manhattan,
                                     Eigen::Vector3d(T_pred.rotation().transpose() * Eigen::Vector3d::UnitZ()));
    r.ms_lines_edges += ms_since(t_vp);
  }
  // Optional roll/pitch from vanishing points (not in the paper, which has no
  // attitude measurement): corrects the prediction and adds a prior.
  std::optional<std::pair<SE3, Matrix6d>> vp_prior;
  if (m.opt.vp_attitude_sigma_deg > 0 && k > 0) {
    if (const auto up = m.up_direction(vp)) {
      const Eigen::Vector3d u_pred = T_pred.rotation().transpose() * Eigen::Vector3d::UnitZ();
      const double ang = std::acos(std::clamp(u_pred.dot(up->up_cam), -1.0, 1.0));
      if (f.T_world_cam_gt) {
        const Eigen::Vector3d u_gt = f.T_world_cam_gt->rotation().transpose() * Eigen::Vector3d::UnitZ();
        spdlog::debug("kf {} vp: {} inliers, vs prediction {:.2f} deg, vs gt {:.2f} deg (prediction vs gt {:.2f})", k,
                      up->inliers, ang / kDeg, std::acos(std::clamp(u_gt.dot(up->up_cam), -1.0, 1.0)) / kDeg,
                      std::acos(std::clamp(u_gt.dot(u_pred), -1.0, 1.0)) / kDeg);
      }
      if (ang < m.opt.vp_gate_deg * kDeg) {
        // R_new = R_pred Q with Q^T u_pred = u_vp (the smallest such rotation): yaw kept.
        const Eigen::Matrix3d Qt = Eigen::Quaterniond::FromTwoVectors(u_pred, up->up_cam).toRotationMatrix();
        const SE3 P(Eigen::Matrix3d(T_pred.rotation() * Qt.transpose()), Eigen::Vector3d(T_pred.translation()));
        // Information only on the body-frame rotations that tilt the up vector.
        const Eigen::Vector3d a = up->up_cam.unitOrthogonal(), b = up->up_cam.cross(a);
        Matrix6d L = Matrix6d::Zero();
        L.block<1, 3>(3, 3) = a.transpose() / (m.opt.vp_attitude_sigma_deg * kDeg);
        L.block<1, 3>(4, 3) = b.transpose() / (m.opt.vp_attitude_sigma_deg * kDeg);
        vp_prior.emplace(P, L);
        T_pred = P;
      }
    }
  }
  // Optional full rotation from the Manhattan vanishing points (not in the
  // paper): drift-free yaw in a Manhattan scene, so association survives
  // fast turns the motion model cannot follow.
  // The Manhattan-frame sample R_wm^T R_wc = Rz(i) R_mc of a used VP rotation.
  std::optional<Eigen::Matrix3d> vp_zmc;
  if (m.opt.vp_rotation_sigma_deg > 0) {
    auto R = m.vp_rotation(vp, T_pred.rotation(), k == 0, m.opt.vp_rotation_gate_deg);
    // A vanishing-point rotation far from the prediction is either the
    // correction of a fast turn or a wrong Manhattan estimate (few lines, a
    // non-Manhattan object): the feature matches decide, through how many of
    // them each rotation explains. Without enough matches, a prediction
    // that came from an odometry is kept.
    if (R && k > 0 && rotation_angle_between(T_pred.rotation(), *R) > m.opt.vp_rotation_agree_deg * kDeg) {
      const KeyframeData& prev = m.kfs.back();
      const std::array<int, 3> per_axis = segments_per_axis(vp);
      if (*std::min_element(per_axis.begin(), per_axis.end()) < m.opt.vp_rotation_far_min_segments) {
        spdlog::debug("kf {} vp rotation far from the prediction on {} / {} / {} segments: refused", k, per_axis[0],
                      per_axis[1], per_axis[2]);
        R.reset();
      } else if (static_cast<int>(matches.size()) >= kMinArbitrationMatches) {
        const Eigen::Matrix3d R_prev = m.graph.pose(prev.pose).rotation();
        const int s_vp = epipolar_support(m.cam, prev.features, features, matches, R->transpose() * R_prev, m.opt.features);
        const int s_pred = epipolar_support(m.cam, prev.features, features, matches,
                                            T_pred.rotation().transpose() * R_prev, m.opt.features);
        spdlog::debug("kf {} vp rotation {:.1f} deg from the prediction: epipolar support {} vs {} of {} matches", k,
                      rotation_angle_between(T_pred.rotation(), *R) / kDeg, s_vp, s_pred, matches.size());
        // Support counts of a few dozen poor matches are noisy: only a clear
        // loss (under half the prediction's) rejects the vanishing points.
        if (2 * s_vp < s_pred) R.reset();
      } else if (odo) {
        R.reset();
      }
    }
    if (R && k > 0) {
      if (f.T_world_cam_gt)
        spdlog::debug("kf {} vp rotation: {:.2f} deg from gt (prediction {:.2f} deg)", k,
                      rotation_angle_between(f.T_world_cam_gt->rotation(), *R) / kDeg,
                      rotation_angle_between(f.T_world_cam_gt->rotation(), T_pred.rotation()) / kDeg);
      // A feature odometry whose rotation the vanishing points contradict
      // (and the matches did not overrule them) has fit wrong-depth points:
      // its translation is not trusted either (TUM cabinet: a PnP off by
      // 8.7 deg / 0.2 m, repeated by the motion model for ten keyframes).
      if (odo && rotation_angle_between(T_pred.rotation(), *R) > m.opt.vp_rotation_agree_deg * kDeg) {
        spdlog::debug("kf {} feature odometry contradicted by the vanishing points: motion model", k);
        odo.reset();
        odo_rejection = "contradicted by the vanishing points";
        r.odometry_ok = false;
        T_pred = m.predict(k);
      }
      T_pred = SE3(*R, Eigen::Vector3d(T_pred.translation()));
      vp_zmc = Eigen::Matrix3d(m.R_world_manhattan->transpose() * *R);
      Matrix6d L = Matrix6d::Zero();
      L.block<3, 3>(3, 3) = Eigen::Matrix3d::Identity() / (m.opt.vp_rotation_sigma_deg * kDeg);
      vp_prior.emplace(T_pred, L);
    }
  }
  // Direct alignment where the feature odometry failed (option): from the
  // prediction, whose rotation is the vanishing points' when they gave one.
  if (m.opt.photometric_fallback && !odo && k > 0 && m.opt.odometry == "features" && !gray.empty() &&
      !m.kfs.back().gray.empty() && m.kfs.back().support.rows == gray.rows) {
    const auto t_pa = std::chrono::steady_clock::now();
    const KeyframeData& prev = m.kfs.back();
    const SE3 T_prev = m.graph.pose(prev.pose);
    // The previous keyframe's own pop-up pixels on the optimised landmark
    // planes at its current pose estimate.
    const cv::Mat depth =
        render_support(m.cam, T_prev, m.map.landmarks(), prev.support, m.opt.popup.max_depth, m.opt.popup.near_clip).depth;
    const SE3 T_init = T_pred.inverse() * T_prev;  // T_cur_prev
    const PhotometricAlignmentResult pa = m.aligner.align(m.cam, prev.gray, depth, gray, T_init, m.opt.photometric);
    const double dR = rotation_angle_between(T_init.rotation(), pa.T_cur_ref.rotation());
    const bool use = pa.ok && dR <= m.opt.photometric_max_rotation_change_deg * kDeg;
    spdlog::debug("kf {} direct alignment: {} points, inliers {:.2f}, rms {:.1f}, rotation change {:.2f} deg{}", k, pa.points,
                  pa.inlier_fraction, pa.rms, dR / kDeg, use ? "" : " (not used)");
    if (use) {
      OdometryEstimate e;
      e.ok = true;
      e.T_prev_cur = pa.T_cur_ref.inverse();
      e.sqrt_info = pose_sqrt_information(Eigen::Vector3d::Constant(m.opt.photometric_sigma_translation),
                                          Eigen::Vector3d::Constant(m.opt.photometric_sigma_rotation_deg * kDeg));
      if (finite_pose(e.T_prev_cur)) {
        odo = e;
        odo_source = "photometric";
        T_pred = T_prev * e.T_prev_cur;
        r.odometry_ok = true;
        ++m.stats.keyframes_photometric_odometry;
      }
    }
    r.ms_odometry += ms_since(t_pa);
  }
  r.T_world_cam_predicted = T_pred;

  // 1. Ground mask (the prediction gives the segmenter the horizon).
  t0 = std::chrono::steady_clock::now();
  cv::Mat mask;
  if (m.opt.use_masks_when_given && !f.ground_mask.empty()) {
    mask = f.ground_mask;
  } else if (!bgr.empty()) {
    SegmentationHints hints;
    hints.camera = m.cam;
    hints.T_world_cam = T_pred;
    hints.stem = f.stem;
    hints.timestamp = f.timestamp;
    SegmentationResult seg = m.segmenter->segment(bgr, hints);
    if (seg.ok) mask = seg.mask;
  }
  // No ground pixel: no ground-wall boundary, nothing to pop up.
  if (!mask.empty() && cv::countNonZero(mask) == 0) mask.release();
  r.ms_segmentation = ms_since(t0);

  // 2. Ground-wall edges.
  t0 = std::chrono::steady_clock::now();
  EdgeSelection sel;
  const Eigen::Vector3d vvp = vertical_vanishing_point(m.cam, T_pred);
  if (!mask.empty()) sel = select_ground_edges(lines, mask, m.opt.edges, &vvp);
  r.ms_lines_edges += ms_since(t0);

  // 3. Pop-up at the predicted pose.
  t0 = std::chrono::steady_clock::now();
  PopupModel model;
  // The image lines cut walls at object tops (a cabinet face is not a wall
  // up to 3 m hiding what is behind it): map depth on synthetic room seed 1
  // 0.61 -> 0.12 m, cabinet 12.9 -> 12.0 cm. Walls are not snapped to the
  // Manhattan frame here (popup_opt): tried, it moved ATE both ways (cabinet
  // 6 -> 21 %, held-out synthetic 3.0 -> 2.1 % on loop60), so the SLAM keeps
  // the edge normals.
  if (!mask.empty()) model = pop_up(m.cam, T_pred, sel.edges, mask, m.popup_opt, lines);
  for (const std::string& w : model.warnings) spdlog::debug("kf {} pop-up: {}", k, w);
  if (!model.warnings.empty()) ++m.stats.keyframes_popup_warnings;
  r.ms_popup = ms_since(t0);

  // 4. Association of the good planes.
  t0 = std::chrono::steady_clock::now();
  KeyframeData kf;
  kf.stamp = f.timestamp;
  kf.stem = f.stem;
  kf.T_odom_cam = f.T_odom_cam;
  std::vector<int> plane_of_model(model.planes.size(), -1);  // model index -> kf.planes index
  std::vector<PlaneObservation> obs;
  for (std::size_t i = 0; i < model.planes.size(); ++i) {
    const PoppedPlane& p = model.planes[i];
    if (!p.good || p.label == PlaneLabel::kNone || !p.plane_cam.coeffs().allFinite() ||
        !p.plane_world.coeffs().allFinite())
      continue;
    if (wall_too_oblique(m.cam, p, T_pred, m.opt.min_wall_view_angle_deg)) {
      ++r.planes_oblique;
      continue;
    }
    plane_of_model[i] = static_cast<int>(kf.planes.size());
    kf.planes.push_back(p);
    obs.push_back({p.label, p.plane_world, p.polygon_world});
  }
  std::vector<int> assoc = associate_planes(obs, m.map, k, m.opt.association);
  // A second ground landmark is never created: the floor is one plane.
  for (std::size_t i = 0; i < obs.size(); ++i)
    if (obs[i].label == PlaneLabel::kGround && assoc[i] < 0 && m.map.ground_id() >= 0) {
      const bool taken = std::find(assoc.begin(), assoc.end(), m.map.ground_id()) != assoc.end();
      if (!taken) assoc[i] = m.map.ground_id();
    }
  r.ms_association = ms_since(t0);
  for (std::size_t i = 0; spdlog::should_log(spdlog::level::debug) && i < obs.size(); ++i) {
    const Eigen::Vector3d n = obs[i].plane_world.normal();
    std::string metrics;
    if (assoc[i] >= 0)
      if (const auto mm = match_plane(obs[i], m.map.at(assoc[i]), m.opt.association))
        metrics = fmt::format("angle {:.1f} dist {:.2f} overlap {:.2f} score {:.2f}", mm->angle_deg, mm->distance,
                              mm->overlap, mm->score);
    spdlog::debug("kf {} plane {} label {} n ({:.2f} {:.2f} {:.2f}) d {:.2f} dist_cam {:.2f} -> landmark {} {}", k, i,
                  static_cast<int>(obs[i].label), n.x(), n.y(), n.z(), obs[i].plane_world.offset(),
                  kf.planes[i].distance_to_camera, assoc[i], metrics);
  }

  // 5. Graph.
  t0 = std::chrono::steady_clock::now();
  kf.pose = m.graph.add_pose(T_pred, f.timestamp);
  kf.T_world_cam_gt = f.T_world_cam_gt;
  kf.odometry = odo.has_value();
  std::optional<SE3> T_prev_cur_factor;  // what the odometry factor to the previous keyframe says
  if (k == 0) {
    const Matrix6d L = pose_sqrt_information(Eigen::Vector3d::Constant(m.opt.motion.first_pose_sigma_translation),
                                             Eigen::Vector3d::Constant(m.opt.motion.first_pose_sigma_rotation_deg * kDeg));
    m.graph.add_pose_prior(kf.pose, T_pred, L);
  } else if (odo) {
    m.graph.add_odometry(m.kfs.back().pose, kf.pose, odo->T_prev_cur, odo->sqrt_info);
    T_prev_cur_factor = odo->T_prev_cur;
  } else {
    // The motion model's relative motion (the same as the prediction's).
    const SE3 vel = m.graph.pose(m.kfs.back().pose).inverse() * m.predict(k);
    T_prev_cur_factor = vel;
    // At the second keyframe there is no velocity yet: "no motion" is a
    // guess, not a constant-velocity prediction.
    const double st = k == 1 ? m.opt.motion.first_motion_sigma_translation : m.opt.motion.sigma_translation;
    const Matrix6d L = pose_sqrt_information(Eigen::Vector3d::Constant(st),
                                             Eigen::Vector3d::Constant(m.opt.motion.sigma_rotation_deg * kDeg));
    m.graph.add_odometry(m.kfs.back().pose, kf.pose, vel, L);
  }
  // Further odometry factors, from the keyframe(s) before the previous one
  // (odometry_skip_keyframes, default 1): another keyframe's pop-up depth
  // and matches, so where their errors are
  // noise two paths average them (TUM cabinet, every keyframe: ATE from
  // frames 0-3 0.117 / 0.101 / 0.091 / 0.093 -> 0.089 / 0.074 / 0.073 /
  // 0.076 m). A bias of the pop-up's depth both share (ICL with the desk
  // front taken for floor) gains weight instead: docs/backend.md. Refused
  // when its rotation disagrees with the prediction, as the vanishing points
  // refuse an odometry.
  for (const auto& [from, e2] : odo_skip) {
    const SE3 T_skip = m.graph.pose(from) * e2.T_prev_cur;
    if (rotation_angle_between(T_skip.rotation(), T_pred.rotation()) <= m.opt.vp_rotation_agree_deg * kDeg) {
      m.graph.add_odometry(from, kf.pose, e2.T_prev_cur, e2.sqrt_info);
      ++m.stats.odometry_skip_factors;
    }
  }
  const auto t_loop = std::chrono::steady_clock::now();
  const bool loop_closed =
      m.opt.odometry == "features" && m.close_loops(k, features, kf.pose, T_pred, f.T_world_cam_gt) > 0;
  const double ms_loop = ms_since(t_loop);  // counted as odometry
  if (T_prev_cur_factor && f.T_world_cam_gt && m.kfs.back().T_world_cam_gt) {
    const SE3 G = m.kfs.back().T_world_cam_gt->inverse() * *f.T_world_cam_gt;
    auto& e = m.stats.motion_error_vs_gt[odo ? odo_source : "motion_model"];
    e.translation_m.push_back((T_prev_cur_factor->translation() - G.translation()).norm());
    e.rotation_deg.push_back(rotation_angle_between(T_prev_cur_factor->rotation(), G.rotation()) / kDeg);
    spdlog::debug("kf {} odometry factor ({}) vs gt: {:.3f} m, {:.2f} deg", k, odo ? odo_source : "motion_model",
                  e.translation_m.back(), e.rotation_deg.back());
  }
  if (vp_prior) {
    kf.vp_prior = m.graph.add_pose_prior(kf.pose, vp_prior->first, vp_prior->second);
    kf.vp_R = vp_prior->first.rotation();
  }
  if (m.opt.motion.height_prior_sigma > 0 && k > 0 && (m.opt.odometry != "file" || m.opt.odometry_file_height_prior)) {
    // Error Log(P^-1 T) has rho ~ R_P^T (t - t_P): its world-z part is row 2 of R_P.
    const double h0 = m.graph.pose(m.kfs.front().pose).translation().z();
    const SE3 P(Eigen::Matrix3d(T_pred.rotation()), Eigen::Vector3d(T_pred.translation().x(), T_pred.translation().y(), h0));
    Matrix6d L = Matrix6d::Zero();
    L.block<1, 3>(2, 0) = P.rotation().row(2) / m.opt.motion.height_prior_sigma;
    m.graph.add_pose_prior(kf.pose, P, L);
  }
  for (std::size_t i = 0; i < kf.planes.size(); ++i) {
    const PoppedPlane& p = kf.planes[i];
    int id = assoc[i];
    if (id < 0) {
      id = m.map.add(p.label, p.plane_world, p.polygon_world, k);
      m.graph_plane.push_back(m.graph.add_plane(p.plane_world, p.label));
      if (p.label == PlaneLabel::kGround && id == m.map.ground_id())
        m.graph.add_ground_prior(m.graph_plane[static_cast<std::size_t>(id)], m.opt.motion.ground_prior_sigma_deg * kDeg,
                                 m.opt.motion.ground_prior_sigma_offset);
      ++r.planes_new;
    } else {
      m.map.observe(id, p.polygon_world, k);
      ++r.planes_associated;
    }
    kf.landmark.push_back(id);
    const PlaneId gid = m.graph_plane[static_cast<std::size_t>(id)];
    const bool wall = p.label == PlaneLabel::kWall;
    // Only floor contacts: a wall popped from the ceiling (not made by this
    // pipeline yet) would need its edge on the ceiling's z.
    const bool edge = wall && p.edge_height == 0 && m.opt.wall_factor != "plane" &&
                      (p.ground_edge.p1 - p.ground_edge.p0).norm() > 1.0;
    if (edge) {
      if (!m.graph.has_vertical_prior(gid)) m.graph.add_vertical_prior(gid, m.opt.wall_vertical_sigma_deg * kDeg);
      m.graph.add_ground_edge(kf.pose, gid, p.ground_edge.p0, p.ground_edge.p1,
                              Eigen::Vector4d(m.cam.fx(), m.cam.fy(), m.cam.cx(), m.cam.cy()), m.opt.edge_sigma_px);
      if (m.opt.top_edge_factors && p.top_height >= PlaneGraph::kMinTopHeight && p.polygon_world.size() == 4) {
        // The observed top line: the popped top edge projected with the pose
        // it was popped at (the image line itself).
        const auto a = m.cam.project(T_pred.inverse() * p.polygon_world[3]);
        const auto b = m.cam.project(T_pred.inverse() * p.polygon_world[2]);
        // Faces of one object in this image (the pop-up's top group) share
        // one top variable: the top a face was seen with holds the camera
        // height for the views of the others.
        if (m.opt.top_edge_shared && p.top_group >= 0)
          for (std::size_t j = 0; j < i; ++j)
            if (kf.planes[j].top_group == p.top_group && kf.landmark[j] >= 0 && kf.landmark[j] != id)
              m.graph.tie_tops(m.graph_plane[static_cast<std::size_t>(kf.landmark[j])], gid);
        const std::optional<double> top = m.graph.top_height(gid);
        const Eigen::Vector4d K(m.cam.fx(), m.cam.fy(), m.cam.cx(), m.cam.cy());
        const auto agree = [&](double x, double ref) { return std::abs(x - ref) <= m.opt.top_edge_agree * ref; };
        const char* what = "refused";
        if (a && b && (top ? agree(p.top_height, *top) : !m.opt.top_edge_confirm)) {
          m.graph.add_top_edge(kf.pose, gid, *a, *b, K, m.opt.edge_sigma_px, p.top_height);
          ++m.stats.top_edge_factors;
          what = top ? "added" : "added, first";
        } else if (a && b && !top) {
          // The first top of this landmark: taken once another keyframe's
          // top agrees with it, and then both are (the pending one first,
          // the landmark's top starting at their mean).
          auto& pend = m.pending_tops[gid];
          const auto it = std::find_if(pend.begin(), pend.end(), [&](const Impl::PendingTop& q) {
            return agree(p.top_height, q.top) && agree(q.top, p.top_height);
          });
          if (it != pend.end()) {
            m.graph.add_top_edge(it->pose, gid, it->a, it->b, K, m.opt.edge_sigma_px, 0.5 * (it->top + p.top_height));
            m.graph.add_top_edge(kf.pose, gid, *a, *b, K, m.opt.edge_sigma_px, p.top_height);
            m.stats.top_edge_factors += 2;
            pend.clear();
            what = "added, confirmed";
          } else {
            pend.push_back({kf.pose, *a, *b, p.top_height});
            what = "pending";
          }
        }
        if (spdlog::should_log(spdlog::level::debug))
          spdlog::debug("kf {} landmark {} top edge at {:.3f} m (landmark's top {}): {}", k, id, p.top_height,
                        top ? fmt::format("{:.3f} m", *top) : std::string("none"), what);
      }
    }
    const bool plane_factor = (!edge || m.opt.wall_factor == "both") &&
                              (p.label != PlaneLabel::kGround || m.opt.motion.ground_measurement);
    kf.factor.push_back(plane_factor ? m.graph.add_plane_measurement(kf.pose, gid, p.plane_cam, m.sqrt_info(p, T_pred))
                                     : -1);
    if (p.label == PlaneLabel::kGround) r.has_ground = true;
  }
  r.planes_measured = static_cast<int>(kf.planes.size());

  // Dense samples for the model (every cloud_step-th pixel of a sent plane).
  if (!model.plane_index.empty() && !bgr.empty()) {
    const int step = m.opt.cloud_step;
    for (int v = step / 2; v < model.plane_index.rows; v += step) {
      const short* row = model.plane_index.ptr<short>(v);
      const cv::Vec3b* img = bgr.ptr<cv::Vec3b>(std::min(v, bgr.rows - 1));
      for (int u = step / 2; u < model.plane_index.cols; u += step) {
        const int pi = row[u];
        if (pi < 0 || pi >= static_cast<int>(plane_of_model.size()) || plane_of_model[static_cast<std::size_t>(pi)] < 0) continue;
        const cv::Vec3b c = img[std::min(u, bgr.cols - 1)];
        kf.pixels.push_back({static_cast<std::uint16_t>(u), static_cast<std::uint16_t>(v),
                             kf.landmark[static_cast<std::size_t>(plane_of_model[static_cast<std::size_t>(pi)])], c[0], c[1], c[2]});
      }
    }
  }
  if (!model.plane_index.empty()) {
    std::vector<int> landmark_of(model.planes.size(), -1);
    for (std::size_t i = 0; i < model.planes.size(); ++i)
      if (plane_of_model[i] >= 0) landmark_of[i] = kf.landmark[static_cast<std::size_t>(plane_of_model[i])];
    kf.support = encode_support(model.plane_index, landmark_of);
  }
  // Features remember the plane they lie on (kf.planes index) for the next
  // keyframes' odometry; only the newest one's (and odometry_skip_keyframes
  // more) are kept.
  if (!features.keypoints.empty()) {
    assign_planes(features, model.plane_index);
    for (int& pl : features.plane)
      pl = pl >= 0 && pl < static_cast<int>(plane_of_model.size()) ? plane_of_model[static_cast<std::size_t>(pl)] : -1;
    kf.features = std::move(features);
  }
  if (m.opt.photometric_fallback && !gray.empty())
    kf.gray = gray.clone();  // a grey input frame may be the caller's reused buffer
  if (!m.kfs.empty()) m.kfs.back().gray = cv::Mat();
  m.kfs.push_back(std::move(kf));

  // 6. Optimisation, 7. re-pop-up.
  // A loop factor spans the graph: the incremental window cannot spread it.
  const bool batch = (k + 1) % m.opt.batch_every == 0 || loop_closed;
  m.solve(batch, &r);
  m.re_pop_all();
  m.pull_planes();
  double ms_backward = 0;  // counted as odometry
  if (m.opt.backward_rotation_min_inliers > 0 && k > 0 && !matches.empty()) {
    const auto t_b = std::chrono::steady_clock::now();
    m.add_backward_rotation(matches);
    ms_backward = ms_since(t_b);
  }
  // The skip factors match odometry_skip_keyframes older keyframes too
  // (counted with the previous one, whose features the backward PnP has just
  // used, and the new one).
  // (Loop closure keeps them all.)
  const auto kept = static_cast<std::size_t>(m.opt.odometry_skip_keyframes) + 2;
  if (!m.opt.loop_closure && m.kfs.size() >= kept) m.kfs[m.kfs.size() - kept].features = FeatureFrame{};
  if (vp_zmc) {
    m.manhattan_samples.emplace_back(m.kfs.back().pose, *vp_zmc);
    m.update_manhattan_frame();
  }
  r.ms_optimisation = ms_since(t0) - ms_backward - ms_loop;
  r.ms_odometry += ms_backward + ms_loop;

  r.T_world_cam = m.graph.pose(m.kfs.back().pose);
  if (spdlog::should_log(spdlog::level::debug)) {
    auto ypr = [](const SE3& T) {  // yaw of the optical axis, tilt of the up vector [deg]
      const Eigen::Vector3d z = T.rotation().col(2), up = T.rotation().transpose() * Eigen::Vector3d::UnitZ();
      return Eigen::Vector2d(std::atan2(z.y(), z.x()) / kDeg, std::acos(std::clamp(-up.y(), -1.0, 1.0)) / kDeg);
    };
    const Eigen::Vector3d tp = T_pred.translation(), to = r.T_world_cam.translation();
    std::string gt;
    if (f.T_world_cam_gt) {
      const Eigen::Vector3d tg = f.T_world_cam_gt->translation();
      gt = fmt::format(" gt ({:.3f} {:.3f} {:.3f}) yaw {:.1f} tilt {:.1f}", tg.x(), tg.y(), tg.z(), ypr(*f.T_world_cam_gt)(0),
                       ypr(*f.T_world_cam_gt)(1));
    }
    spdlog::debug("kf {} pose: predicted ({:.3f} {:.3f} {:.3f}) optimised ({:.3f} {:.3f} {:.3f}) yaw {:.1f} tilt {:.1f}{}", k,
                  tp.x(), tp.y(), tp.z(), to.x(), to.y(), to.z(), ypr(r.T_world_cam)(0), ypr(r.T_world_cam)(1), gt);
  }
  const PoseConstraint pc = m.graph.pose_constraint(m.kfs.back().pose);
  r.under_constrained = !pc.fully_constrained;
  if (!r.has_ground) ++m.stats.keyframes_without_ground;
  if (r.planes_measured == 0) ++m.stats.keyframes_without_planes;
  if (r.odometry_ok) ++(m.opt.odometry == "file" ? m.stats.keyframes_file_odometry : m.stats.keyframes_feature_odometry);
  if (r.odometry_ok && odo_source == "features" && odo_map_depth) ++m.stats.keyframes_map_depth_odometry;
  if (!r.odometry_ok && !odo_rejection.empty()) ++m.stats.odometry_rejections[odo_rejection];
  if (r.under_constrained) ++m.stats.keyframes_under_constrained;
  r.ms_total = ms_since(t_total);
  auto& st = m.stats.stage_ms;
  st["odometry"].push_back(r.ms_odometry);
  st["segmentation"].push_back(r.ms_segmentation);
  st["lines_edges"].push_back(r.ms_lines_edges);
  st["popup"].push_back(r.ms_popup);
  st["association"].push_back(r.ms_association);
  st["optimisation"].push_back(r.ms_optimisation);
  st["total"].push_back(r.ms_total);
  ++m.stats.keyframes;
  return r;
}

SlamOutput SlamSystem::finish() {
  Impl& m = *impl_;
  if (m.finished) throw Error("SlamSystem::finish called twice");
  m.finished = true;
  for (int it = 0; it < m.opt.final_iterations; ++it) {
    m.solve(true, nullptr);
    m.re_pop_all();
  }
  m.pull_planes();
  m.rebuild_extents();

  SlamOutput out;
  for (const KeyframeData& kf : m.kfs) {
    out.trajectory.push_back({kf.stamp, m.graph.pose(kf.pose)});
    out.stems.push_back(kf.stem);
    out.support.push_back(kf.support);
  }
  // An object face is rendered up to its estimated top: a keyframe that did
  // not find the top line popped it to full height, over what stands behind
  // the object (TUM cabinet keyframe 22: 1.2 m too near on 5 % of the image).
  out.landmarks = m.landmarks_with_tops(m.opt.object_tops);
  // Dense model: each keyframe's pop-up pixels on the optimised planes, a
  // floor pixel on the object top that hides the floor (as in the depth).
  const std::vector<ObjectTop> tops = object_tops(out.landmarks);
  for (const KeyframeData& kf : m.kfs) {
    const SE3 T = m.graph.pose(kf.pose);
    // Each landmark's plane in this camera, computed once per keyframe.
    std::unordered_map<int, std::pair<Eigen::Vector3d, double>> plane_cam;
    for (const PixelSample& s : kf.pixels) {
      const Landmark& L = out.landmarks.at(static_cast<std::size_t>(s.landmark));  // the map's, with the tops
      auto it = plane_cam.find(s.landmark);
      if (it == plane_cam.end()) {
        const Plane pc = L.plane_world.transformed_to(T);
        it = plane_cam.emplace(s.landmark, std::make_pair(pc.normal(), pc.offset())).first;
      }
      const auto& [n, d] = it->second;
      const Eigen::Vector3d ray = m.cam.ray(Eigen::Vector2d(s.u, s.v));
      const double den = n.dot(ray);
      if (std::abs(den) < 1e-9) continue;
      double z = -d / den;
      if (!(z > m.opt.popup.near_clip && z <= m.opt.popup.max_depth)) continue;
      if (L.label == PlaneLabel::kGround && !tops.empty()) z = floor_depth_before_tops(tops, T, ray, z);
      const Eigen::Vector3d X = T * Eigen::Vector3d(z * ray);
      if (!X.allFinite()) continue;
      if (L.top_height > 0 && X.z() > L.top_height) continue;
      CloudPoint c;
      c.p = X.cast<float>();
      c.label = static_cast<std::uint8_t>(L.label);
      c.plane = L.id;
      cv::Vec3b col = m.opt.cloud_color == "image"   ? cv::Vec3b(s.b, s.g, s.r)
                      : m.opt.cloud_color == "plane" ? plane_color(L.id)
                                                     : label_color(L.label);
      c.b = col[0], c.g = col[1], c.r = col[2];
      out.cloud.push_back(c);
    }
  }
  const GraphStats gs = m.graph.stats();
  m.stats.poses = gs.poses;
  m.stats.planes = gs.planes;
  m.stats.factors = gs.factors;
  out.stats = m.stats;
  return out;
}

SE3 SlamSystem::pose(int k) const { return impl_->graph.pose(impl_->kfs.at(static_cast<std::size_t>(k)).pose); }
const LandmarkMap& SlamSystem::map() const { return impl_->map; }
const Camera& SlamSystem::camera() const { return impl_->cam; }
int SlamSystem::keyframes() const { return static_cast<int>(impl_->kfs.size()); }

std::vector<PoppedPlane> SlamSystem::map_planes() const { return renderable_planes(impl_->map.landmarks()); }

std::vector<PoppedPlane> renderable_planes(const std::vector<Landmark>& landmarks) {
  std::vector<PoppedPlane> out;
  for (const Landmark& L : landmarks) {
    if (!L.plane_world.coeffs().allFinite() || L.polygon_world.size() < 3) continue;
    PoppedPlane p;
    p.label = L.label;
    p.plane_world = L.plane_world;
    p.polygon_world = L.polygon_world;
    p.good = true;
    out.push_back(std::move(p));
  }
  // Object tops (mapping/object_top.h), labelled ground: the label set has
  // no horizontal surface above the floor.
  for (const ObjectTop& t : object_tops(landmarks)) {
    PoppedPlane p;
    p.label = PlaneLabel::kGround;
    p.plane_world = Plane(Eigen::Vector4d(0, 0, 1, -t.height));
    for (const Eigen::Vector3d& X : t.corners()) p.polygon_world.push_back(X);
    p.good = true;
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace popslam
