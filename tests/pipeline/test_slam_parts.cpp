// The parts SlamSystem::process calls, each on its own (pipeline/*.h):
// front end, motion tracker, Manhattan attitude, graph builder, loop closer,
// keyframe store. Rendered frames of the synthetic room at their GT poses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "popslam/core/error.h"
#include "popslam/geometry/so3.h"
#include "popslam/pipeline/appearance_candidates.h"
#include "popslam/pipeline/front_end.h"
#include "popslam/pipeline/graph_builder.h"
#include "popslam/pipeline/keyframe_store.h"
#include "popslam/pipeline/loop_closer.h"
#include "popslam/pipeline/manhattan_attitude.h"
#include "popslam/pipeline/motion_tracker.h"
#include "popslam/pipeline/slam_system.h"
#include "popslam/synth/synth_sequence.h"
#include "../small_scene.h"

using namespace popslam;

namespace {

constexpr double kDeg = M_PI / 180.0;

synth::SynthSequence render(const char* preset) { return test::small_scene(preset, 20); }

const synth::SynthSequence& room() {
  static const synth::SynthSequence seq = render("room");
  return seq;
}

FrameInput input(const synth::SynthFrame& f) { return {f.timestamp, "f", f.rgb, f.ground_mask, f.T_world_cam, {}}; }

}  // namespace

// Grey frames are expanded, colour ones get a grey copy, others are refused
// with the frame named; the front end pops the room up at the GT pose with
// the frame's own mask.
TEST(SlamParts, FrontEndPopsUpARenderedFrame) {
  const auto& seq = room();
  const FrameInput f = input(seq.frames[0]);
  const FrameImages img = frame_images(f);
  ASSERT_EQ(img.gray.type(), CV_8UC1);
  ASSERT_EQ(img.bgr.type(), CV_8UC3);
  FrameInput grey = f;
  grey.rgb = img.gray;
  EXPECT_EQ(frame_images(grey).bgr.type(), CV_8UC3);
  FrameInput wide = f;
  wide.stem = "frame_7";
  f.rgb.convertTo(wide.rgb, CV_16UC3);
  try {
    frame_images(wide);
    ADD_FAILURE() << "a 16-bit image was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame_7"), std::string::npos);
  }
  SlamOptions opt;
  FrontEnd front(seq.camera, opt);
  const LineSegments lines = front.detect_lines(img.gray);
  EXPECT_GT(lines.size(), 10u);
  const FrontEndResult r = front.pop_up(0, f, img, lines, *f.T_world_cam_gt);
  ASSERT_FALSE(r.mask.empty());
  EXPECT_EQ(cv::countNonZero(r.mask != f.ground_mask), 0);  // the frame's mask, as given
  ASSERT_TRUE(r.model.has_ground());
  // Popped at the GT pose, the ground is the floor z = 0 (to the render's precision).
  EXPECT_NEAR(r.model.planes[0].plane_world.offset(), 0.0, 0.02);
  int walls = 0;
  for (const PoppedPlane& p : r.model.planes) walls += p.label == PlaneLabel::kWall && p.good;
  EXPECT_GE(walls, 1);
}

// The graph builder: a first keyframe makes a landmark of every kept plane;
// the same pop-up again at the same pose is associated with all of them.
TEST(SlamParts, GraphBuilderAssociatesARepeatedPopup) {
  const auto& seq = room();
  const FrameInput f = input(seq.frames[0]);
  SlamOptions opt;
  FrontEnd front(seq.camera, opt);
  const FrameImages img = frame_images(f);
  const LineSegments lines = front.detect_lines(img.gray);
  const SE3 T = *f.T_world_cam_gt;
  const FrontEndResult fe = front.pop_up(0, f, img, lines, T);
  GraphBuilder g(seq.camera, opt);
  SlamStats stats;
  KeyframeStore kfs;
  for (int k = 0; k < 2; ++k) {
    PlaneAssociation a = g.associate(fe.model, T, k);
    ASSERT_FALSE(a.planes.empty());
    Keyframe kf;
    kf.planes = a.planes;
    kf.pose = g.add_pose(T, k);
    if (k == 0)
      g.add_pose_prior(kf.pose, T, pose_sqrt_information(Eigen::Vector3d::Constant(1e-3), Eigen::Vector3d::Constant(1e-3)));
    else
      g.add_motion(kf.pose, {kfs.back().pose, SE3(), pose_sqrt_information(Eigen::Vector3d::Constant(0.1),
                                                                            Eigen::Vector3d::Constant(0.1))});
    const PlaneUpdate u = g.add_planes(k, kf, a.landmark, T, stats);
    EXPECT_EQ(u.planes_new, k == 0 ? static_cast<int>(a.planes.size()) : 0) << k;
    EXPECT_EQ(u.planes_associated, k == 0 ? 0 : static_cast<int>(a.planes.size())) << k;
    EXPECT_TRUE(u.has_ground);
    EXPECT_EQ(kf.landmark.size(), kf.planes.size());
    kfs.push_back(std::move(kf));
  }
  g.solve(true, stats);
  g.re_pop_all(kfs);
  g.pull_planes(stats);
  EXPECT_EQ(stats.rejected_solves, 0);
  // Both keyframes at the truth: the solve keeps them there.
  for (const Keyframe& kf : kfs) EXPECT_LT((g.pose(kf.pose).translation() - T.translation()).norm(), 1e-3);
  // The extents rebuilt from the keyframes' polygons keep ids and planes.
  const LandmarkMap fresh = rebuilt_extents(g.map(), kfs, nullptr);
  ASSERT_EQ(fresh.size(), g.map().size());
  for (std::size_t id = 0; id < fresh.size(); ++id)
    EXPECT_EQ(fresh.at(static_cast<int>(id)).plane_world.coeffs(), g.map().at(static_cast<int>(id)).plane_world.coeffs());
}

// The motion tracker's constant-velocity model: at the second keyframe the
// first pose with the first-motion sigma; then the last motion repeated.
TEST(SlamParts, MotionTrackerPredictsConstantVelocity) {
  const auto& seq = room();
  SlamOptions opt;
  GraphBuilder g(seq.camera, opt);
  MotionTracker tracker(seq.camera, opt);
  KeyframeStore kfs(2);
  const SE3 T0(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1));
  const SE3 T1(Eigen::Matrix3d(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(0.2, 0, 1));
  kfs[0].pose = g.add_pose(T0, 0);
  kfs[1].pose = g.add_pose(T1, 1);
  KeyframeStore first(kfs.begin(), kfs.begin() + 1);
  EXPECT_EQ(tracker.predict(1, first, g).translation(), T0.translation());
  const MotionFactor f1 = tracker.motion_model_factor(1, first, g);
  EXPECT_NEAR(f1.sqrt_info(0, 0), 1.0 / opt.motion.first_motion_sigma_translation, 1e-12);
  // T2 = T1 (T0^-1 T1): 0.2 deg more about z (level, so the kept up changes nothing).
  const SE3 T2 = tracker.predict(2, kfs, g);
  const SE3 expected = T1 * (T0.inverse() * T1);
  EXPECT_LT((T2.translation() - expected.translation()).norm(), 1e-12);
  EXPECT_LT(rotation_angle_between(T2.rotation(), expected.rotation()), 1e-9);
  const MotionFactor f2 = tracker.motion_model_factor(2, kfs, g);
  EXPECT_EQ(f2.from, kfs[1].pose);
  EXPECT_NEAR(f2.sqrt_info(0, 0), 1.0 / opt.motion.sigma_translation, 1e-12);
}

// The Manhattan attitude: the first keyframe fixes the Manhattan frame (no
// prior yet); a later keyframe predicted 3 deg off in yaw is turned back
// towards its GT rotation and gets a rotation prior. The corridor preset:
// the room's boxes are turned 17-36 deg and its vanishing points lock onto
// them (the gate then refuses the rotation, as it should).
TEST(SlamParts, ManhattanAttitudeCorrectsAYawError) {
  const synth::SynthSequence seq = render("corridor");
  SlamOptions opt;
  FrontEnd front(seq.camera, opt);
  ManhattanAttitude att(seq.camera, opt);
  const auto vp_of = [&](const synth::SynthFrame& f, const std::optional<Eigen::Vector3d>& up) {
    return att.estimate(front.detect_lines(frame_images(input(f)).gray), up);
  };
  const synth::SynthFrame& f0 = seq.frames[0];
  const VanishingPointResult vp0 = vp_of(f0, std::nullopt);
  ASSERT_TRUE(vp0.ok) << vp0.message;
  const AttitudeUpdate a0 = att.correct(0, vp0, f0.T_world_cam, f0.T_world_cam, ArbitrationInput{}, [] { return SE3(); });
  EXPECT_FALSE(a0.prior);
  // A later frame whose vanishing points rest on two or more segments per
  // axis (what manhattan.rotation_far_min_segments asks of a far rotation).
  const auto off_by_3deg = [](const SE3& T) {
    return SE3(Eigen::Matrix3d(Eigen::AngleAxisd(3 * kDeg, Eigen::Vector3d::UnitZ()) * T.rotation()),
               Eigen::Vector3d(T.translation()));
  };
  std::size_t i5 = 1;
  VanishingPointResult vp5;
  for (; i5 < seq.frames.size(); ++i5) {
    const SE3 o = off_by_3deg(seq.frames[i5].T_world_cam);
    vp5 = vp_of(seq.frames[i5], Eigen::Vector3d(o.rotation().transpose() * Eigen::Vector3d::UnitZ()));
    int n[3] = {0, 0, 0};
    for (int a : vp5.assignment)
      if (a >= 0 && a < 3) ++n[a];
    if (vp5.ok && n[0] >= 2 && n[1] >= 2 && n[2] >= 2) break;
  }
  ASSERT_LT(i5, seq.frames.size()) << "no frame with two segments on each axis";
  const synth::SynthFrame& f5 = seq.frames[i5];
  const SE3 off = off_by_3deg(f5.T_world_cam);

  ArbitrationInput arb;  // no matches: a rotation within rotation_agree_deg needs none
  const AttitudeUpdate a5 = att.correct(static_cast<int>(i5), vp5, off, f5.T_world_cam, arb, [&] { return off; });
  ASSERT_TRUE(a5.prior);
  ASSERT_TRUE(a5.R_manhattan_cam);
  const double before = rotation_angle_between(off.rotation(), f5.T_world_cam.rotation());
  const double after = rotation_angle_between(a5.T_pred.rotation(), f5.T_world_cam.rotation());
  // Vanishing points of clean renders: within a degree (0.10 deg median on
  // synthetic frames, popup-eval --synthetic-vp).
  EXPECT_LT(after, 1.0 * kDeg) << "before " << before / kDeg << " deg";
  EXPECT_EQ(a5.T_pred.translation(), off.translation());
  EXPECT_FALSE(a5.odometry_contradicted);
}

// Loop closure looks only at keyframes far enough back along the path, and
// does nothing when off or without features.
TEST(SlamParts, LoopCloserNeedsPathAndFeatures) {
  const auto& seq = room();
  SlamOptions opt;
  GraphBuilder g(seq.camera, opt);
  MotionTracker tracker(seq.camera, opt);
  LoopCloser loops(seq.camera, opt);
  SlamStats stats;
  KeyframeStore kfs(1);
  kfs[0].pose = g.add_pose(seq.frames[0].T_world_cam, 0);
  kfs[0].features = extract_features(frame_images(input(seq.frames[0])).gray, opt.odometry.features);
  const FeatureFrame cur = extract_features(frame_images(input(seq.frames[1])).gray, opt.odometry.features);
  ASSERT_FALSE(cur.points.empty());
  // One keyframe a few centimetres back: not a loop (loop_closure.min_path).
  EXPECT_TRUE(loops.find(1, cur, seq.frames[1].T_world_cam, std::nullopt, kfs, g, tracker, stats).empty());
  EXPECT_EQ(stats.loop_attempts, 0);
  SlamOptions off = opt;
  off.loop_closure.enabled = false;
  off.loop_closure.min_path = 0;
  LoopCloser none(seq.camera, off);
  EXPECT_TRUE(none.find(1, cur, seq.frames[1].T_world_cam, std::nullopt, kfs, g, tracker, stats).empty());
  EXPECT_TRUE(loops.find(1, FeatureFrame{}, seq.frames[1].T_world_cam, std::nullopt, kfs, g, tracker, stats).empty());
  EXPECT_EQ(stats.loop_attempts, 0);
}

// The direct odometry in the SLAM (odometry.source = direct): every frame is
// tracked, keyframes come by motion, every frame gets a final pose on its
// keyframe's, a forced keyframe comes where asked.
TEST(SlamParts, DirectOdometryTracksEveryFrameAndPicksKeyframes) {
  const auto& seq = room();
  SlamOptions opt;
  opt.start.from = StartMode::kGroundTruth;
  opt.odometry.source = OdometrySource::kDirect;  // the frames carry their masks
  SlamSystem slam(seq.camera, opt);
  int keyframes = 0, tracked = 0;
  std::vector<std::string> reasons;
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    FrameInput f = input(seq.frames[i]);
    f.timestamp = seq.frames[i].timestamp;
    const FrameResult r = slam.add_frame(f, i == 15);  // frame 15: forced
    EXPECT_TRUE(r.T_world_cam.all_finite());
    EXPECT_EQ(r.keyframe, r.kf.has_value());
    keyframes += r.keyframe;
    tracked += r.tracked;
    if (r.keyframe) reasons.push_back(r.keyframe_reason);
    if (i == 15) {
      EXPECT_TRUE(r.keyframe);
    }
  }
  const SlamOutput out = slam.finish();
  ASSERT_EQ(out.frames.size(), seq.frames.size());
  ASSERT_EQ(out.trajectory.size(), static_cast<std::size_t>(keyframes));
  EXPECT_EQ(reasons.front(), "first");
  EXPECT_NE(std::find(reasons.begin(), reasons.end(), "every"), reasons.end());
  // 0.63 m in 20 frames at 2-3 m of depth: keyframes by distance (0.15 of
  // the median depth), but not every frame.
  EXPECT_GE(keyframes, 3);
  EXPECT_LT(keyframes, 10);
  EXPECT_EQ(tracked, static_cast<int>(seq.frames.size()) - 1);  // no frame lost on clean renders
  EXPECT_EQ(out.stats.frames_tracked, tracked);
  // A keyframe's frame pose is its keyframe's.
  std::size_t k = 0;
  for (const StampedPose& p : out.frames) {
    if (k < out.trajectory.size() && p.t == out.trajectory[k].t) {
      EXPECT_LT((p.T_world_cam.translation() - out.trajectory[k].T_world_cam.translation()).norm(), 1e-12);
      ++k;
    }
  }
  EXPECT_EQ(k, out.trajectory.size());
}

// The appearance candidates' gap and temporal consistency on real frames
// (TUM cabinet keyframes 0-29, a frame without features, then 0, 1, 2
// again): the revisit's candidate comes only at its third keyframe in a row
// (consistency 3) and is the frame itself (its own image scores highest); a
// frame without features ends every streak.
TEST(SlamParts, AppearanceCandidatesNeedConsecutiveAgreement) {
  const std::string dir = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes/raw_imgs/";
  const FeatureOdometryOptions fo = SlamOptions{}.odometry.features;  // as the SLAM extracts them
  auto descriptors = [&](int i) {
    const cv::Mat img = cv::imread(dir + cv::format("%04d_rgb_raw.jpg", i), cv::IMREAD_GRAYSCALE);
    EXPECT_FALSE(img.empty()) << i;
    return extract_features(img, fo).descriptors;
  };
  LoopClosureOptions lo;
  lo.appearance = true;
  SlamStats::AppearanceLoops st;
  AppearanceCandidates c(lo);
  int id = 0;
  for (int i = 0; i < 30; ++i) {
    const auto m = c.next(id, descriptors(i), st);
    // Nothing 20 keyframes back before id 20, and no streak of 3 before 22.
    if (id < 22) {
      EXPECT_FALSE(m) << id;
    }
    ++id;
  }
  // Frames 20-29 may have streaks on the first ones (the cabinet looks alike
  // from many sides): a frame without features ends them.
  EXPECT_FALSE(c.next(id++, cv::Mat(), st));
  EXPECT_FALSE(c.next(id++, descriptors(0), st));
  EXPECT_FALSE(c.next(id++, descriptors(1), st));
  const auto m = c.next(id++, descriptors(2), st);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->id, 2);
  EXPECT_GE(m->score, lo.min_score);
  EXPECT_EQ(st.queries, 33);
  // An empty frame (no features) is not queried and ends the streak.
  EXPECT_FALSE(c.next(id++, cv::Mat(), st));
  EXPECT_EQ(st.queries, 33);
  EXPECT_FALSE(c.next(id++, descriptors(3), st));
}
