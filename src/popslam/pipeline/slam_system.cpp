#include "popslam/pipeline/slam_system.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

#include "popslam/backend/plane_noise.h"
#include "popslam/core/error.h"
#include "popslam/core/timing.h"
#include "popslam/geometry/so3.h"
#include "popslam/mapping/object_top.h"
#include "popslam/odometry/direct_odometry.h"
#include "popslam/odometry/feature_matching.h"
#include "popslam/odometry/two_view_rotation.h"
#include "popslam/pipeline/front_end.h"
#include "popslam/pipeline/keyframe_store.h"
#include "popslam/pipeline/loop_closer.h"
#include "popslam/pipeline/loop_plane_merger.h"
#include "popslam/pipeline/motion_tracker.h"
#include "popslam/pipeline/odometry_test_noise.h"

namespace popslam {

namespace {

constexpr double kDeg = M_PI / 180.0;

// Logs the predicted and optimised pose of keyframe k (yaw of the optical
// axis, tilt of the up vector), against the ground truth when known.
void log_pose(int k, const SE3& T_pred, const SE3& T_opt, const std::optional<SE3>& T_gt) {
  auto ypr = [](const SE3& T) {
    const Eigen::Vector3d z = T.rotation().col(2), up = T.rotation().transpose() * Eigen::Vector3d::UnitZ();
    return Eigen::Vector2d(std::atan2(z.y(), z.x()) / kDeg, std::acos(std::clamp(-up.y(), -1.0, 1.0)) / kDeg);
  };
  const Eigen::Vector3d tp = T_pred.translation(), to = T_opt.translation();
  std::string gt;
  if (T_gt) {
    const Eigen::Vector3d tg = T_gt->translation();
    gt = fmt::format(" gt ({:.3f} {:.3f} {:.3f}) yaw {:.1f} tilt {:.1f}", tg.x(), tg.y(), tg.z(), ypr(*T_gt)(0),
                     ypr(*T_gt)(1));
  }
  spdlog::debug("kf {} pose: predicted ({:.3f} {:.3f} {:.3f}) optimised ({:.3f} {:.3f} {:.3f}) yaw {:.1f} tilt {:.1f}{}", k,
                tp.x(), tp.y(), tp.z(), to.x(), to.y(), to.z(), ypr(T_opt)(0), ypr(T_opt)(1), gt);
}

}  // namespace

struct SlamSystem::Impl {
  Camera cam;
  SlamOptions opt;
  OutputOptions outputs;
  FrontEnd front;
  MotionTracker tracker;
  ManhattanAttitude manhattan;
  LoopCloser loops;
  GraphBuilder graph;
  KeyframeStore kfs;
  SlamStats stats;
  bool finished = false;
  // Direct odometry (odometry.source = direct | hybrid): the tracker, the
  // last keyframe's pop-up depth, and every frame's keyframe and motion from it.
  std::optional<DirectOdometry> direct;
  cv::Mat popup_depth, popup_sigma;
  struct FramePose {
    double stamp;
    std::size_t keyframe;
    SE3 T_key_cur;
  };
  std::vector<FramePose> frame_poses;
  // The start (start.from = vp): an up given for the first keyframe, the
  // first keyframes' own gravity, and their verdict on the start.
  std::optional<Eigen::Vector3d> start_up;
  // The first keyframes' gravity samples, each at its rotation from the
  // first keyframe by a chain of rotations between consecutive keyframes
  // that owe nothing to the vanishing points (the direct tracking's, else
  // the feature matches' essential matrix): not at its graph pose, which
  // the vanishing-point rotation priors have turned to the keyframe's own
  // vertical (the check would agree with itself). A link without such a
  // rotation ends the sampling.
  std::vector<GravitySample> gravity_samples;
  std::optional<Eigen::Matrix3d> R_chain;
  std::optional<StartConfirmation> confirmation;

  void confirm_start_gravity(const VanishingPointResult& vp, const SE3& T_first, const FrameTrack* direct,
                             const FeatureFrame* prev, const FeatureFrame& cur, const std::vector<cv::DMatch>& matches);

  Impl(const Camera& c, SlamOptions o, OutputOptions out)
      : cam(c),
        opt(std::move(o)),
        outputs(out),
        front(cam, opt),
        tracker(cam, opt),
        manhattan(cam, opt),
        loops(cam, opt),
        graph(cam, opt) {}
};

// start.from = vp: the keyframe's own gravity joins the samples until the
// first start.confirm_keyframes keyframes are in; then (and at each further
// keyframe while they do not agree, up to twice as many) the verdict
// (pipeline/start_confirmation.h).
void SlamSystem::Impl::confirm_start_gravity(const VanishingPointResult& vp, const SE3& T_first,
                                             const FrameTrack* direct, const FeatureFrame* prev,
                                             const FeatureFrame& cur, const std::vector<cv::DMatch>& matches) {
  Impl& m = *this;
  const StartOptions& so = m.opt.start;
  if (so.from != StartMode::kVanishingPoints || so.confirm_keyframes == 0) return;
  if (m.confirmation && (m.confirmation->decided || m.kfs.size() > 2 * static_cast<std::size_t>(so.confirm_keyframes)))
    return;
  const int k = static_cast<int>(m.kfs.size());  // before this keyframe is stored
  if (k == 0) {
    m.R_chain = T_first.rotation();
  } else if (m.R_chain) {
    // The direct tracking's rotation where it tracked (photometric, on the
    // keyframe's depth: a tilted floor moves its translation more than its
    // rotation), else the feature matches' essential matrix.
    std::optional<Eigen::Matrix3d> R_b_a;
    std::string how;
    if (direct && direct->ok) {
      R_b_a = direct->T_cur_key.rotation();
      how = "direct tracking";
    } else if (const auto rot = prev ? two_view_rotation(m.cam, *prev, cur, matches) : std::nullopt) {
      R_b_a = rot->R_b_a;
      how = fmt::format("two-view rotation by {} of {} matches, parallax {:.1f} deg", rot->inliers, matches.size(),
                        rot->parallax_deg);
    }
    spdlog::debug("start check: kf {} {}", k,
                  R_b_a ? "rotation from the previous by the " + how
                        : fmt::format("no rotation from the previous but the vanishing points' ({} matches): the sampling ends",
                                      matches.size()));
    if (R_b_a)
      m.R_chain = *m.R_chain * R_b_a->transpose();
    else
      m.R_chain.reset();
  }
  if (vp.ok && m.R_chain) {
    GravitySample g;
    g.keyframe = k;
    g.R_world_cam = *m.R_chain;
    g.up_cam = vp.R_world_cam.row(2).transpose().normalized();
    g.segments = vp.inliers;
    m.gravity_samples.push_back(g);
    if (spdlog::should_log(spdlog::level::debug)) {
      const Eigen::Vector3d w = g.R_world_cam * g.up_cam;
      spdlog::debug("start check: kf {} gravity sample {:.2f} deg from the world z ({} segments)", k,
                    angle_between_directions(w, Eigen::Vector3d::UnitZ()) / kDeg, vp.inliers);
    }
  }
  if (k + 1 < so.confirm_keyframes) return;
  // The first sample must be the first keyframe's: its camera is the start's.
  if (m.gravity_samples.empty() || m.gravity_samples.front().keyframe != 0) {
    m.confirmation = StartConfirmation{};
    m.confirmation->message = "the first keyframe has no vertical vanishing point";
  } else {
    m.confirmation = confirm_start(m.gravity_samples, so);
  }
  m.stats.start.samples = m.confirmation->samples;
  m.stats.start.outliers = m.confirmation->outliers;
  m.stats.start.correction_deg = m.confirmation->correction_deg;
  m.stats.start.sigma_deg = m.confirmation->sigma_deg;
  m.stats.start.confirmed = m.confirmation->confirmed;
  m.stats.start.message = m.confirmation->message;
  spdlog::debug("start check after {} keyframes: {}", k + 1, m.confirmation->message);
}

SlamSystem::SlamSystem(const Camera& cam, SlamOptions opt, OutputOptions outputs) {
  cam.check("slam camera");
  if (!cam.is_standard()) throw Error("SlamSystem needs a standard camera (fy > 0, no distortion)");
  opt.check();
  outputs.check();
  impl_ = std::make_unique<Impl>(cam, std::move(opt), outputs);
  if (impl_->opt.odometry.source == OdometrySource::kFeatures) impl_->stats.match_kernel = automatic_match_kernel();
}

SlamSystem::~SlamSystem() = default;

KeyframeResult SlamSystem::process(const FrameInput& f) { return process(f, nullptr); }

KeyframeResult SlamSystem::process(const FrameInput& f, const FrameTrack* direct) {
  Impl& m = *impl_;
  if (m.finished) throw Error("SlamSystem::process after finish()");
  const SlamOptions& opt = m.opt;
  const auto t_total = std::chrono::steady_clock::now();
  KeyframeResult r;
  r.keyframe = static_cast<int>(m.kfs.size());
  r.timestamp = f.timestamp;
  const int k = r.keyframe;

  // 1. Lines (the vanishing-point start needs them before the pose). The
  //    Manhattan frame is found once per image: before the pose only at the
  //    first keyframe (or without manhattan.up_from_prediction), else at the
  //    prediction, whose up picks the vertical axis.
  const FrameImages img = frame_images(f);
  auto t0 = std::chrono::steady_clock::now();
  const LineSegments lines = m.front.detect_lines(img.gray);
  const bool vp_after_prediction = opt.manhattan.up_from_prediction && k > 0;
  VanishingPointResult vp;
  if (!vp_after_prediction) vp = m.manhattan.estimate(lines, std::nullopt);
  r.ms_lines_edges = ms_since(t0);

  // 2. Motion: odometry from the previous keyframe(s), else the motion model.
  TrackedMotion motion = m.tracker.track(k, img.gray, f, m.kfs, m.graph, direct);
  // For tests and evaluation only: seeded noise on the measurements (off by default).
  if (opt.odometry.test_noise.enabled()) {
    if (motion.odometry)
      motion.odometry->T_prev_cur = with_test_noise(motion.odometry->T_prev_cur, opt.odometry.test_noise, k, 0);
    for (std::size_t i = 0; i < motion.skip.size(); ++i)
      motion.skip[i].T_from_to = with_test_noise(motion.skip[i].T_from_to, opt.odometry.test_noise, k, static_cast<int>(i) + 1);
  }
  r.odometry_inliers = motion.inliers;
  r.direct_overruled = motion.direct_overruled;
  m.stats.keyframes_direct_overruled += motion.direct_overruled;
  r.odometry_ok = motion.odometry.has_value();
  r.ms_odometry = motion.ms;
  std::string init;
  SE3 T_pred = k == 0            ? m.manhattan.initial_pose(f, vp, init, m.start_up)
               : motion.odometry ? m.graph.pose(m.kfs.back().pose) * motion.odometry->T_prev_cur
                                 : m.tracker.predict(k, m.kfs, m.graph);
  if (k == 0) m.stats.init = init;
  if (!T_pred.all_finite()) T_pred = k == 0 ? SE3() : m.graph.pose(m.kfs.back().pose);

  // 3. Attitude from the vanishing points.
  if (vp_after_prediction) {
    const auto t_vp = std::chrono::steady_clock::now();
    vp = m.manhattan.estimate(lines, Eigen::Vector3d(T_pred.rotation().transpose() * Eigen::Vector3d::UnitZ()));
    r.ms_lines_edges += ms_since(t_vp);
  }
  ArbitrationInput arb;
  arb.has_odometry = motion.odometry.has_value();
  arb.matches = &motion.matches;
  arb.features = &motion.features;
  if (k > 0) {
    arb.prev_features = &m.kfs.back().features;
    arb.R_world_prev = m.graph.pose(m.kfs.back().pose).rotation();
  }
  const AttitudeUpdate att = m.manhattan.correct(k, vp, T_pred, f.T_world_cam_gt, arb,
                                                 [&] { return m.tracker.predict(k, m.kfs, m.graph); });
  T_pred = att.T_pred;
  if (att.odometry_contradicted) {
    motion.odometry.reset();
    motion.rejection = "contradicted by the vanishing points";
    r.odometry_ok = false;
  }

  // 4. Direct alignment where the feature odometry failed (optional): from
  //    the prediction, whose rotation is the vanishing points' when they gave one.
  const double ms_before_fallback = motion.ms;
  if (m.tracker.photometric(k, img.gray, T_pred, m.kfs, m.graph, motion)) {
    T_pred = m.graph.pose(m.kfs.back().pose) * motion.odometry->T_prev_cur;
    r.odometry_ok = true;
    ++m.stats.keyframes_photometric_odometry;
  }
  r.ms_odometry += motion.ms - ms_before_fallback;
  r.T_world_cam_predicted = T_pred;

  // 5. Pop-up at the predicted pose: ground mask, edges, plane model.
  FrontEndResult fe = m.front.pop_up(k, f, img, lines, T_pred);
  if (tracks_every_frame(opt.odometry.source)) {  // the pop-up reuses its buffers
    fe.model.depth.copyTo(m.popup_depth);
    fe.model.depth_sigma.copyTo(m.popup_sigma);
  }
  if (fe.warnings > 0) ++m.stats.keyframes_popup_warnings;
  r.ms_segmentation = fe.ms_segmentation;
  r.ms_lines_edges += fe.ms_edges;
  r.ms_popup = fe.ms_popup;

  // 6. Association of the good planes.
  t0 = std::chrono::steady_clock::now();
  PlaneAssociation assoc = m.graph.associate(fe.model, T_pred, k);
  r.planes_oblique = assoc.oblique;
  r.ms_association = ms_since(t0);

  // 7. Loop closure: older keyframes near the prediction (counted as odometry).
  t0 = std::chrono::steady_clock::now();
  const std::vector<MotionFactor> loop_factors =
      m.loops.find(k, motion.features, T_pred, f.T_world_cam_gt, m.kfs, m.graph, m.tracker, m.stats);
  r.ms_odometry += ms_since(t0);

  // 8. Graph: the pose, its motion factors and priors, the plane measurements.
  t0 = std::chrono::steady_clock::now();
  Keyframe kf;
  kf.stamp = f.timestamp;
  kf.stem = f.stem;
  kf.T_odom_cam = f.T_odom_cam;
  kf.planes = std::move(assoc.planes);
  kf.pose = m.graph.add_pose(T_pred, f.timestamp);
  kf.T_world_cam_gt = f.T_world_cam_gt;
  kf.odometry = motion.odometry.has_value();
  std::optional<SE3> T_prev_cur_factor;  // what the odometry factor to the previous keyframe says
  if (k == 0) {
    const Matrix6d L = pose_sqrt_information(Eigen::Vector3d::Constant(opt.motion.first_pose_sigma_translation),
                                             Eigen::Vector3d::Constant(opt.motion.first_pose_sigma_rotation_deg * kDeg));
    m.graph.add_pose_prior(kf.pose, T_pred, L);
  } else {
    const MotionFactor main = motion.odometry
                                  ? MotionFactor{m.kfs.back().pose, motion.odometry->T_prev_cur, motion.odometry->sqrt_info}
                                  : m.tracker.motion_model_factor(k, m.kfs, m.graph);
    m.graph.add_motion(kf.pose, main);
    T_prev_cur_factor = main.T_from_to;
  }
  // Further odometry factors from the keyframe(s) before the previous one:
  // another keyframe's pop-up depth and matches, so where their errors are
  // noise two paths average them. Refused when the rotation disagrees with
  // the prediction, as the vanishing points refuse an odometry.
  for (const MotionFactor& s : motion.skip) {
    const SE3 T_skip = m.graph.pose(s.from) * s.T_from_to;
    if (rotation_angle_between(T_skip.rotation(), T_pred.rotation()) <= opt.manhattan.rotation_agree_deg * kDeg) {
      m.graph.add_motion(kf.pose, s);
      ++m.stats.odometry_skip_factors;
    }
  }
  for (const MotionFactor& l : loop_factors) m.graph.add_motion(kf.pose, l);
  if (const auto err = T_prev_cur_factor ? motion_error_vs_gt(*T_prev_cur_factor, m.kfs.back().T_world_cam_gt,
                                                               f.T_world_cam_gt)
                                         : std::nullopt) {
    const std::string source = motion.odometry ? motion.source : "motion_model";
    auto& e = m.stats.motion_error_vs_gt[source];
    e.translation_m.push_back(err->first);
    e.rotation_deg.push_back(err->second);
    spdlog::debug("kf {} odometry factor ({}) vs gt: {:.3f} m, {:.2f} deg", k, source, e.translation_m.back(),
                  e.rotation_deg.back());
  }
  if (att.prior) {
    kf.vp_prior = m.graph.add_pose_prior(kf.pose, att.prior->first, att.prior->second);
    kf.vp_R = att.prior->first.rotation();
  }
  if (opt.motion.height_prior_sigma > 0 && k > 0 &&
      (opt.odometry.source != OdometrySource::kFile || opt.odometry.file.height_prior))
    m.graph.add_height_prior(kf.pose, T_pred, m.graph.pose(m.kfs.front().pose).translation().z());
  const PlaneUpdate pu = m.graph.add_planes(k, kf, assoc.landmark, T_pred, m.stats);
  r.planes_new = pu.planes_new;
  r.planes_associated = pu.planes_associated;
  r.has_ground = pu.has_ground;
  r.planes_measured = static_cast<int>(kf.planes.size());

  // The start's check: this keyframe's gravity sample.
  m.confirm_start_gravity(vp, k == 0 ? T_pred : m.graph.pose(m.kfs.front().pose), direct,
                          k > 0 ? &m.kfs.back().features : nullptr, motion.features, motion.matches);

  // 9. The keyframe stored: dense samples, support, features on their planes.
  store_popup(kf, fe.model, assoc.plane_of_model, img.bgr, m.outputs.cloud_step,
              m.outputs.cloud_color == CloudColor::kImage, std::move(motion.features));
  kf.edges = selected_edges(fe.edges.edges, fe.model, assoc.plane_of_model);
  if (opt.odometry.photometric.enabled && !img.gray.empty())
    kf.gray = img.gray.clone();  // a grey input frame may be the caller's reused buffer
  if (!m.kfs.empty()) m.kfs.back().gray = cv::Mat();
  m.kfs.push_back(std::move(kf));

  // 10. Optimisation and re-pop-up (a loop factor spans the graph: the
  //     incremental window cannot spread it), the backward rotation check,
  //     the Manhattan frame.
  const bool batch = (k + 1) % opt.optimisation.batch_every == 0 || !loop_factors.empty();
  m.graph.solve(batch, m.stats);
  m.graph.re_pop_all(m.kfs);
  m.graph.pull_planes(m.stats);
  if (!loop_factors.empty() && opt.loop_closure.merge.enabled) {
    // The walls seen at both ends, one plane again now that the drift is out
    // (Sec. IV-D): merged, and the graph solved with them.
    std::vector<int> ends;
    for (const MotionFactor& l : loop_factors)
      for (std::size_t i = 0; i < m.kfs.size(); ++i)
        if (m.kfs[i].pose == l.from) ends.push_back(static_cast<int>(i));
    if (merge_loop_planes(m.graph, m.kfs, k, ends, opt.loop_closure.merge, opt.top_edges.agree, m.stats) > 0) {
      m.graph.solve(true, m.stats);
      m.graph.re_pop_all(m.kfs);
      m.graph.pull_planes(m.stats);
    }
  }
  double ms_backward = 0;  // counted as odometry
  if (opt.odometry.backward_rotation_min_inliers > 0 && k > 0 && !motion.matches.empty()) {
    const auto t_b = std::chrono::steady_clock::now();
    if (const auto b = m.tracker.backward_rotation(m.kfs, m.graph, motion.matches)) {
      const Keyframe& prev = m.kfs[m.kfs.size() - 2];
      m.graph.add_motion(prev.pose, b->factor);
      ++m.stats.backward_rotation_factors;
      if (b->drop_vp) {
        m.graph.graph().remove_pose_prior(prev.vp_prior);
        ++m.stats.backward_rotation_vp_dropped;
      }
    }
    ms_backward = ms_since(t_b);
  }
  // Only the newest keyframe's features (and odometry.skip_keyframes more,
  // and the previous one's the backward PnP has just used) are kept, unless
  // loop closure needs them all.
  const auto kept = static_cast<std::size_t>(opt.odometry.skip_keyframes) + 2;
  if (!opt.loop_closure.enabled && m.kfs.size() >= kept) m.kfs[m.kfs.size() - kept].features = FeatureFrame{};
  if (att.R_manhattan_cam) m.manhattan.add_sample(m.kfs.back().pose, *att.R_manhattan_cam, m.graph.graph());
  r.ms_optimisation = ms_since(t0) - ms_backward;
  r.ms_odometry += ms_backward;

  r.T_world_cam = m.graph.pose(m.kfs.back().pose);
  if (spdlog::should_log(spdlog::level::debug)) log_pose(k, T_pred, r.T_world_cam, f.T_world_cam_gt);
  const PoseConstraint pc = m.graph.graph().pose_constraint(m.kfs.back().pose);
  r.under_constrained = !pc.fully_constrained;
  if (!r.has_ground) ++m.stats.keyframes_without_ground;
  if (r.planes_measured == 0) ++m.stats.keyframes_without_planes;
  if (r.odometry_ok && motion.source == "direct")
    ++m.stats.keyframes_direct_odometry;
  else if (r.odometry_ok)
    ++(opt.odometry.source == OdometrySource::kFile ? m.stats.keyframes_file_odometry
                                                     : m.stats.keyframes_feature_odometry);
  if (r.odometry_ok && motion.source == "features" && motion.map_depth) ++m.stats.keyframes_map_depth_odometry;
  if (!r.odometry_ok && !motion.rejection.empty()) ++m.stats.odometry_rejections[motion.rejection];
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
  const GraphStats gs = m.graph.graph().counts();
  m.stats.per_keyframe.push_back({f.timestamp, f.stem, r.odometry_ok ? motion.source : "motion_model", "every",
                                  r.planes_measured, gs.planes, gs.factors, r.under_constrained});
  ++m.stats.keyframes;
  return r;
}

FrameResult SlamSystem::add_frame(const FrameInput& f, bool force_keyframe) {
  Impl& m = *impl_;
  if (m.finished) throw Error("SlamSystem::add_frame after finish()");
  FrameResult fr;
  if (!tracks_every_frame(m.opt.odometry.source)) {
    fr.kf = process(f);
    fr.keyframe = true;
    fr.keyframe_reason = "every";
    fr.T_world_cam = fr.kf->T_world_cam;
    m.frame_poses.push_back({f.timestamp, m.kfs.size() - 1, SE3()});
    return fr;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const cv::Mat gray = frame_images(f).gray;
  if (!m.direct) m.direct.emplace(m.cam, m.opt.odometry.direct.tracking);
  std::optional<SE3> T_new_old;  // the new keyframe's motion from the old one, when tracked
  std::optional<FrameTrack> track;  // the new keyframe's tracking (none for the first)
  if (m.kfs.empty()) {
    fr.keyframe_reason = "first";
  } else {
    FrameTrack ft = m.direct->track(gray);
    fr.tracked = ft.ok;
    fr.ms_tracking = ms_since(t0);
    m.stats.stage_ms["tracking"].push_back(fr.ms_tracking);
    if (ft.ok) ++m.stats.frames_tracked;
    if (spdlog::should_log(spdlog::level::debug)) {
      const Eigen::Vector3d t = ft.T_cur_key.inverse().translation();
      spdlog::debug("frame {}: tracked {} ({}), {:.0f} % of the keyframe's points in view, inliers {:.2f}, rms {:.1f}, "
                    "moved ({:.3f} {:.3f} {:.3f}) m over median depth {:.2f} m; stereo {} fused, {} reset, {} conflicts",
                    f.stem, ft.ok ? "yes" : "no", ft.reason, 100 * ft.overlap, ft.inlier_fraction, ft.rms, t.x(), t.y(),
                    t.z(), m.direct->median_depth(), ft.stereo.fused, ft.stereo.replaced, ft.stereo.conflicts);
    }
    if (ft.ok && !ft.keyframe_needed && !force_keyframe) {
      const SE3 T_key_cur = ft.T_cur_key.inverse();
      m.frame_poses.push_back({f.timestamp, m.kfs.size() - 1, T_key_cur});
      fr.T_world_cam = m.graph.pose(m.kfs.back().pose) * T_key_cur;
      return fr;
    }
    fr.keyframe_reason = !ft.ok ? "lost" : force_keyframe ? "every" : ft.reason;
    if (!ft.ok) spdlog::debug("frame {}: direct tracking lost ({})", f.stem, ft.reason);
    if (ft.ok) T_new_old = ft.T_cur_key;
    track = std::move(ft);
  }
  ++m.stats.keyframe_reasons[fr.keyframe_reason];
  if (!m.kfs.empty()) fr.finished = SemiDenseDepth{m.kfs.back().stem, m.direct->keyframe_depth().depth()};
  fr.kf = process(f, track ? &*track : nullptr);
  m.stats.per_keyframe.back().reason = fr.keyframe_reason;
  fr.keyframe = true;
  fr.T_world_cam = fr.kf->T_world_cam;
  // Its depth: the old keyframe's propagated where tracked (and not
  // overruled by the features), and its pop-up fused in.
  if (fr.kf->direct_overruled) T_new_old.reset();
  const auto t1 = std::chrono::steady_clock::now();
  m.direct->start_keyframe(gray, m.popup_depth, m.popup_sigma, T_new_old);
  m.stats.stage_ms["keyframe_depth"].push_back(ms_since(t1));
  m.frame_poses.push_back({f.timestamp, m.kfs.size() - 1, SE3()});
  return fr;
}

namespace {

// The dense model: each keyframe's pop-up pixels on the optimised planes, a
// floor pixel on the object top that hides the floor (as in the depth).
std::vector<CloudPoint> dense_cloud(const Camera& cam, const KeyframeStore& kfs, const GraphBuilder& graph,
                                    const std::vector<Landmark>& landmarks, const OutputOptions& outputs,
                                    const PopupOptions& popup) {
  std::vector<CloudPoint> cloud;
  // One point per occupied cube (the first keyframe's): a room seen a thousand times is
  // one room of points. Cube indices keep 21 bits each, so they repeat every 2^21 cubes
  // (42 km at 2 cm): only points that far apart can share a key, and no indoor map spans that.
  std::unordered_set<std::uint64_t> occupied;
  const auto cube_key = [&](const Eigen::Vector3d& X) {
    std::uint64_t key = 0;
    for (int i = 0; i < 3; ++i)
      key = (key << 21) | (static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(X[i] / outputs.cloud_voxel))) &
                           ((1u << 21) - 1));
    return key;
  };
  const std::vector<ObjectTop> tops = object_tops(landmarks);
  for (const Keyframe& kf : kfs) {
    const SE3 T = graph.pose(kf.pose);
    // Each landmark's plane in this camera, computed once per keyframe.
    std::unordered_map<int, std::pair<Eigen::Vector3d, double>> plane_cam;
    for (const PixelSample& s : expand_samples(kf.support, kf.samples)) {
      const Landmark& L = landmarks.at(static_cast<std::size_t>(s.landmark));  // the map's, with the tops
      auto it = plane_cam.find(s.landmark);
      if (it == plane_cam.end()) {
        const Plane pc = L.plane_world.transformed_to(T);
        it = plane_cam.emplace(s.landmark, std::make_pair(pc.normal(), pc.offset())).first;
      }
      const auto& [n, d] = it->second;
      const Eigen::Vector3d ray = cam.ray(Eigen::Vector2d(s.u, s.v));
      const double den = n.dot(ray);
      if (std::abs(den) < 1e-9) continue;
      double z = -d / den;
      if (!(z > popup.near_clip && z <= popup.max_depth)) continue;
      if (L.label == PlaneLabel::kGround && !tops.empty()) z = floor_depth_before_tops(tops, T, ray, z);
      const Eigen::Vector3d X = T * Eigen::Vector3d(z * ray);
      if (!X.allFinite()) continue;
      if (L.top_height > 0 && X.z() > L.top_height) continue;
      if (outputs.cloud_voxel > 0 && !occupied.insert(cube_key(X)).second) continue;
      CloudPoint c;
      c.p = X.cast<float>();
      c.label = static_cast<std::uint8_t>(L.label);
      c.plane = L.id;
      const cv::Vec3b col = outputs.cloud_color == CloudColor::kImage   ? cv::Vec3b(s.b, s.g, s.r)
                            : outputs.cloud_color == CloudColor::kPlane ? plane_color(L.id)
                                                                        : label_color(L.label);
      c.b = col[0], c.g = col[1], c.r = col[2];
      cloud.push_back(c);
    }
  }
  return cloud;
}

}  // namespace

SlamOutput SlamSystem::finish() {
  Impl& m = *impl_;
  if (m.finished) throw Error("SlamSystem::finish called twice");
  m.finished = true;
  for (int it = 0; it < m.opt.optimisation.final_iterations; ++it) {
    m.graph.solve(true, m.stats);
    m.graph.re_pop_all(m.kfs);
  }
  m.graph.pull_planes(m.stats);
  m.graph.rebuild_extents(m.kfs);

  SlamOutput out;
  if (m.direct && m.direct->has_keyframe() && !m.kfs.empty())
    out.last_semi_dense = SemiDenseDepth{m.kfs.back().stem, m.direct->keyframe_depth().depth()};
  for (const Impl::FramePose& fp : m.frame_poses)
    out.frames.push_back({fp.stamp, m.graph.pose(m.kfs[fp.keyframe].pose) * fp.T_key_cur});
  for (const Keyframe& kf : m.kfs) {
    out.trajectory.push_back({kf.stamp, m.graph.pose(kf.pose)});
    out.stems.push_back(kf.stem);
    // The edges' planes as landmark ids (loop merges renamed kf.landmark).
    KeyframeEdges e{m.cam.width(), m.cam.height(), kf.edges};
    for (KeyframeEdge& x : e.edges) x.plane = x.plane >= 0 ? kf.landmark[static_cast<std::size_t>(x.plane)] : -1;
    out.edges.push_back(std::move(e));
  }
  // An object face is rendered up to its estimated top: a keyframe that did
  // not find the top line popped it to full height, over what stands behind
  // the object.
  out.landmarks = m.graph.landmarks_with_tops(m.outputs.object_tops);
  out.cloud = dense_cloud(m.cam, m.kfs, m.graph, out.landmarks, m.outputs, m.opt.popup);
  // The supports move out (the cloud's samples were their last use here): not
  // a second copy of each at the run's peak.
  for (Keyframe& kf : m.kfs) out.support.push_back(std::move(kf.support));
  const GraphStats gs = m.graph.graph().stats();
  m.stats.poses = gs.poses;
  m.stats.planes = gs.planes;
  m.stats.factors = gs.factors;
  out.stats = m.stats;
  return out;
}

std::string SlamSystem::start_blocker(const FrameInput& f) {
  Impl& m = *impl_;
  if (m.opt.start.from != StartMode::kVanishingPoints) return {};
  const FrameImages img = frame_images(f);
  if (img.gray.empty()) return "no image";
  const VanishingPointResult vp = m.manhattan.estimate(m.front.detect_lines(img.gray), std::nullopt);
  if (!vp.ok) return "no vertical vanishing point (" + vp.message + ")";
  const SE3 T = pose_from_up(vp.R_world_cam.row(2).transpose(), m.opt.start.camera_height);
  const double floor = m.front.floor_fraction(f, img, T);
  if (floor < m.opt.start.min_floor_fraction)
    return fmt::format("the floor covers {:.1f} % of the image, start.min_floor_fraction is {:.1f} %", 100 * floor,
                       100 * m.opt.start.min_floor_fraction);
  return {};
}

void SlamSystem::set_start_up(const Eigen::Vector3d& up_cam) {
  if (!impl_->kfs.empty()) throw Error("SlamSystem::set_start_up after the first frame");
  if (!(up_cam.allFinite() && up_cam.norm() > 0)) throw Error("SlamSystem::set_start_up: up must be finite and non-zero");
  impl_->start_up = up_cam.normalized();
}

const std::optional<StartConfirmation>& SlamSystem::start_confirmation() const { return impl_->confirmation; }

SE3 SlamSystem::pose(int k) const { return impl_->graph.pose(impl_->kfs.at(static_cast<std::size_t>(k)).pose); }
const LandmarkMap& SlamSystem::map() const { return impl_->graph.map(); }
const Camera& SlamSystem::camera() const { return impl_->cam; }
int SlamSystem::keyframes() const { return static_cast<int>(impl_->kfs.size()); }

std::vector<PoppedPlane> SlamSystem::map_planes() const { return renderable_planes(impl_->graph.map().landmarks()); }

}  // namespace popslam
