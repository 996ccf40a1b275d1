#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>
#include <vector>

#include "popslam/core/error.h"
#include "popslam/io/calibration.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/odometry/direct_odometry.h"
#include "popslam/synth/renderer.h"
#include "../small_scene.h"

using namespace popslam;

namespace {

using test::grey;

struct VoRun {
  std::vector<SE3> T_world_cam;  // per frame, frame 0 = identity
  int keyframes = 1, lost = 0;
  double ms_align = 0, ms_depth = 0;
};

// Direct odometry over n frames (grey images) with a "pop-up" depth and
// sigma for each keyframe (depth_of); poses relative to frame 0.
template <class Gray, class Depth>
VoRun run_vo(const Camera& cam, int n, Gray gray_of, Depth depth_of, DirectOdometryOptions opt = {}) {
  DirectOdometry vo(cam, opt);
  VoRun r;
  SE3 T_world_key;
  {
    const auto [z, s] = depth_of(0);
    vo.start_keyframe(gray_of(0), z, s, std::nullopt);
  }
  r.T_world_cam.push_back(SE3());
  for (int i = 1; i < n; ++i) {
    const cv::Mat g = gray_of(i);
    const FrameTrack ft = vo.track(g);
    EXPECT_TRUE(ft.T_cur_key.all_finite());
    r.ms_align += ft.ms_align;
    r.ms_depth += ft.ms_depth;
    if (!ft.ok) ++r.lost;
    const SE3 T_world_cur = T_world_key * ft.T_cur_key.inverse();
    r.T_world_cam.push_back(T_world_cur);
    if (ft.keyframe_needed || !ft.ok) {
      const auto [z, s] = depth_of(i);
      vo.start_keyframe(g, z, s, ft.ok ? std::optional<SE3>(ft.T_cur_key) : std::nullopt);
      T_world_key = T_world_cur;
      ++r.keyframes;
    }
  }
  return r;
}

// RMS translation error and path length of poses against GT poses (both
// relative to their first).
std::pair<double, double> rms_error(const std::vector<SE3>& est, const std::vector<SE3>& gt) {
  double ss = 0, path = 0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const SE3 G = gt[0].inverse() * gt[i];
    ss += (est[i].translation() - G.translation()).squaredNorm();
    if (i > 0) path += (gt[i].translation() - gt[i - 1].translation()).norm();
  }
  return {std::sqrt(ss / static_cast<double>(est.size())), path};
}

}  // namespace

// Rendered frames of the synthetic room (320x240, 30 Hz, sensor noise,
// vignetting, exposure drift): every frame tracked, keyframes by motion; each
// keyframe's "pop-up" is the rendered depth (an exact pop-up of the room's
// planes), with the options' 10 % sigma.
TEST(DirectOdometry, TracksRenderedFramesOfTheRoom) {
  const synth::SynthSequence seq = test::small_scene("room", 60);
  std::vector<SE3> gt;
  for (const auto& f : seq.frames) gt.push_back(f.T_world_cam);
  const auto gray_of = [&](int i) { return grey(seq.frames[static_cast<std::size_t>(i)].rgb); };
  const auto depth_of = [&](int i) { return std::make_pair(seq.frames[static_cast<std::size_t>(i)].depth, cv::Mat()); };
  const VoRun r = run_vo(seq.camera, static_cast<int>(seq.frames.size()), gray_of, depth_of);
  // The ablation (issue 30): plain direct odometry, no pop-up depth.
  DirectOdometryOptions plain_opt;
  plain_opt.popup_depth = false;
  const VoRun plain = run_vo(seq.camera, static_cast<int>(seq.frames.size()), gray_of, depth_of, plain_opt);
  const auto [rms, path] = rms_error(r.T_world_cam, gt);
  const double rms_plain = rms_error(plain.T_world_cam, gt).first;
  std::printf("room: %zu frames, %d keyframes, %d lost, rms %.4f m over %.2f m (%.2f %%), %.2f ms align, %.2f ms depth per "
              "frame; plain direct: %d keyframes, %d lost, rms %.4f m\n",
              seq.frames.size(), r.keyframes, r.lost, rms, path, 100 * rms / path, r.ms_align / (seq.frames.size() - 1),
              r.ms_depth / (seq.frames.size() - 1), plain.keyframes, plain.lost, rms_plain);
  EXPECT_EQ(r.lost, 0);
  // 2 m of path at 30 Hz need a new keyframe every ~0.3-0.45 m (distance 0.15
  // of a 2-3 m median depth): at least 3.
  EXPECT_GE(r.keyframes, 3);
  // Measured 3.8 % (no graph, nothing corrects the drift); a drift twice
  // that fails. The few edges of a white room constrain a sideways motion
  // and a turn alike, so a few mm per frame accumulate.
  EXPECT_LT(rms / path, 0.08);
  // The paper's claim: the pop-up's metric depth, against a plain start from
  // a constant depth (no scale), at least halves the error.
  EXPECT_LT(2 * rms, rms_plain);
}

// Real images: ICL-NUIM office kt3 (a test set: reported, nothing tuned on
// it), every frame; the keyframes' "pop-up" is ICL's simulated sensor depth.
TEST(DirectOdometry, TracksIclEveryFrame) {
  const std::string dir = std::string(POPSLAM_SHARED_DIR) + "/data/icl_office_kt3";
  Camera cam = load_camera("icl");
  Sequence seq = read_sequence(dir);
  to_standard_convention(cam, seq);
  const int n = static_cast<int>(seq.frames.size());
  ASSERT_GE(n, 90);
  std::vector<SE3> gt;
  for (int i = 0; i < n; ++i) gt.push_back(*seq.frames[static_cast<std::size_t>(i)].T_world_cam_gt);
  const VoRun r = run_vo(
      cam, n, [&](int i) { return load_gray(seq.frames[static_cast<std::size_t>(i)].rgb_path); },
      [&](int i) {
        return std::make_pair(load_depth(seq.frames[static_cast<std::size_t>(i)].depth_path, seq.depth_scale), cv::Mat());
      });
  const auto [rms, path] = rms_error(r.T_world_cam, gt);
  std::printf("ICL kt3: %d frames, %d keyframes, %d lost, rms %.4f m over %.2f m (%.2f %%), %.2f ms align, %.2f ms depth per frame\n",
              n, r.keyframes, r.lost, rms, path, 100 * rms / path, r.ms_align / (n - 1), r.ms_depth / (n - 1));
  EXPECT_EQ(r.lost, 0);
  // Measured 5.4 cm over these frames. The camera shakes by ~1 cm between
  // frames (0.3 m of path in 100 frames) and the far, flat office walls
  // confuse a sideways translation with a turn. Bound: better than no
  // motion at all (the first pose for every frame: 7.9 cm rms here).
  EXPECT_LT(rms, 0.079);
}

// Bad frames: a black frame and a saturated one lose the tracking (never a
// NaN pose); a frame identical to the keyframe aligns at identity.
TEST(DirectOdometry, BadFramesLoseTrackingWithoutNan) {
  const synth::SynthSequence seq = test::small_scene("room", 3);
  DirectOdometry vo(seq.camera, DirectOdometryOptions{});
  const cv::Mat g0 = grey(seq.frames[0].rgb);
  vo.start_keyframe(g0, seq.frames[0].depth, cv::Mat(), std::nullopt);
  const FrameTrack same = vo.track(g0);
  ASSERT_TRUE(same.ok);
  EXPECT_LT(same.T_cur_key.translation().norm(), 1e-3);
  EXPECT_FALSE(same.keyframe_needed);
  for (const cv::Mat& bad : {cv::Mat(g0.size(), CV_8U, cv::Scalar(0)), cv::Mat(g0.size(), CV_8U, cv::Scalar(255))}) {
    const FrameTrack t = vo.track(bad);
    EXPECT_FALSE(t.ok);
    EXPECT_TRUE(t.T_cur_key.all_finite());
    EXPECT_FALSE(t.reason.empty());
  }
  // After a loss the caller restarts from the frame's pop-up; the next frame tracks.
  vo.start_keyframe(grey(seq.frames[1].rgb), seq.frames[1].depth, cv::Mat(), std::nullopt);
  EXPECT_TRUE(vo.track(grey(seq.frames[2].rgb)).ok);
  EXPECT_THROW(vo.start_keyframe(cv::Mat(10, 10, CV_8U), cv::Mat(), cv::Mat(), std::nullopt), Error);
}

// A sudden 90 deg turn between two frames (the room rendered from the first
// frame's position, turned about the vertical towards a corner; the other
// way faces a blank wall whose one baseboard leaves a sideways step
// unobservable): the tracking reports the loss (or asks for a keyframe),
// never a NaN pose, and a keyframe restarted there tracks the next frame.
TEST(DirectOdometry, SuddenTurnIsLostAndRecovered) {
  const synth::SynthSequence seq = test::small_scene("room", 2);
  synth::RenderOptions ro;
  ro.width = 320;
  ro.height = 240;
  ro.samples = 1;
  const synth::Renderer renderer(synth::compile_scene(synth::preset_scene("room")), ro);
  const SE3& T0 = seq.frames[0].T_world_cam;
  const SE3 turn(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix(), Eigen::Vector3d::Zero());
  const SE3 T_turned(turn.rotation() * T0.rotation(), T0.translation());
  const synth::RenderedFrame turned = renderer.render(T_turned, 0.1, 3);
  DirectOdometry vo(seq.camera, DirectOdometryOptions{});
  vo.start_keyframe(grey(seq.frames[0].rgb), seq.frames[0].depth, cv::Mat(), std::nullopt);
  ASSERT_TRUE(vo.track(grey(seq.frames[1].rgb)).ok);
  const FrameTrack t = vo.track(grey(turned.rgb));
  EXPECT_TRUE(t.T_cur_key.all_finite());
  // A 90 deg turn leaves no keyframe point in view: lost, or a keyframe asked for.
  EXPECT_TRUE(!t.ok || t.keyframe_needed) << t.reason;
  vo.start_keyframe(grey(turned.rgb), turned.depth, cv::Mat(), std::nullopt);
  const SE3 step(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.02, 0, 0));
  const synth::RenderedFrame next = renderer.render(T_turned * step, 0.133, 4);
  const FrameTrack n = vo.track(grey(next.rgb));
  ASSERT_TRUE(n.ok) << n.reason;
  // 2 cm sideways, recovered to better than half the step (the room's
  // frame-to-frame error is a few mm).
  const double err = (n.T_cur_key.inverse().translation() - step.translation()).norm();
  std::printf("after the turn: 2 cm step tracked to %.4f m\n", err);
  EXPECT_LT(err, 0.01);
}
