// Speed of the semi-dense keyframe depth (odometry/keyframe_depth.h), one
// core, 640x480 ICL-NUIM office kt3 frames at their GT relative poses: one
// small-baseline stereo update, the pop-up depth's fusion (rules (1)/(2)) and
// the propagation to the next keyframe. Issue 30's target: a keyframe's depth
// update and fusion <= 10 ms. Counters: semi-dense pixels, and bytes per
// keyframe (the map's images: grey, two gradients, inverse depth, variance,
// mask, conflicts). And the direct odometry's frame tracking
// (odometry/direct_odometry.h): one frame aligned to the keyframe, without
// and with the stereo update that follows it (issue 30's target: >= 100
// frames per second for the tracking).
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <string>

#include "popslam/io/calibration.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/odometry/direct_odometry.h"
#include "popslam/odometry/keyframe_depth.h"

using namespace popslam;

namespace {

struct IclPair {
  Camera cam;
  cv::Mat key_gray, key_depth, cur_gray;
  SE3 T_cur_key;
};

IclPair load_pair(std::size_t cur) {
  const std::string dir = std::string(POPSLAM_SHARED_DIR) + "/data/icl_office_kt3";
  IclPair p{load_camera("icl"), {}, {}, {}, {}};
  Sequence seq = read_sequence(dir);
  to_standard_convention(p.cam, seq);
  p.key_gray = load_gray(seq.frames[0].rgb_path);
  p.key_depth = load_depth(seq.frames[0].depth_path, seq.depth_scale);
  p.cur_gray = load_gray(seq.frames[cur].rgb_path);
  p.T_cur_key = seq.frames[cur].T_world_cam_gt->inverse() * *seq.frames[0].T_world_cam_gt;
  return p;
}

}  // namespace

static void BM_KeyframeDepth_Update(benchmark::State& state) {
  cv::setNumThreads(1);
  const IclPair p = load_pair(30);
  KeyframeDepth kd(p.cam, p.key_gray, KeyframeDepthOptions{});
  kd.set_constant(2.0, 0.5);
  for (auto _ : state) {
    state.PauseTiming();
    KeyframeDepth fresh = kd;
    state.ResumeTiming();
    benchmark::DoNotOptimize(fresh.update(p.cur_gray, p.T_cur_key));
  }
  state.counters["semi_dense_px"] = cv::countNonZero(kd.semi_dense());
  const double bytes = static_cast<double>(p.key_gray.total()) * (4 * 5 + 1 + 1);
  state.counters["bytes_per_keyframe"] = bytes;
}
BENCHMARK(BM_KeyframeDepth_Update)->Unit(benchmark::kMillisecond);

static void BM_KeyframeDepth_FusePopup(benchmark::State& state) {
  cv::setNumThreads(1);
  const IclPair p = load_pair(30);
  KeyframeDepth kd(p.cam, p.key_gray, KeyframeDepthOptions{});
  for (auto _ : state) benchmark::DoNotOptimize(kd.fuse_depth(p.key_depth, cv::Mat(), 0.1));
}
BENCHMARK(BM_KeyframeDepth_FusePopup)->Unit(benchmark::kMillisecond);

static void BM_KeyframeDepth_Propagate(benchmark::State& state) {
  cv::setNumThreads(1);
  const IclPair p = load_pair(30);
  KeyframeDepth kd(p.cam, p.key_gray, KeyframeDepthOptions{});
  kd.fuse_depth(p.key_depth, cv::Mat(), 0.1);
  for (auto _ : state) benchmark::DoNotOptimize(kd.propagate(p.T_cur_key, p.cur_gray));
}
BENCHMARK(BM_KeyframeDepth_Propagate)->Unit(benchmark::kMillisecond);

// Frame 1 tracked against keyframe 0 (its ICL depth as the pop-up's), from
// the last frame's pose each time: the per-frame work of the direct odometry.
static void BM_DirectOdometry_Track(benchmark::State& state) {
  cv::setNumThreads(1);
  const IclPair p = load_pair(1);
  DirectOdometryOptions opt;
  opt.stereo = state.range(0) != 0;
  DirectOdometry vo(p.cam, opt);
  int frames = 0;
  for (auto _ : state) {
    state.PauseTiming();
    vo.start_keyframe(p.key_gray, p.key_depth, cv::Mat(), std::nullopt);
    state.ResumeTiming();
    const FrameTrack t = vo.track(p.cur_gray);
    benchmark::DoNotOptimize(t);
    frames += t.ok;
  }
  state.counters["tracked"] = benchmark::Counter(frames, benchmark::Counter::kAvgIterations);
  state.counters["keyframe_bytes"] = static_cast<double>(vo.bytes());
}
BENCHMARK(BM_DirectOdometry_Track)->Arg(0)->Arg(1)->ArgName("stereo")->Unit(benchmark::kMillisecond);

// A new keyframe: the old depth propagated, the pop-up fused, the pyramids built.
static void BM_DirectOdometry_NewKeyframe(benchmark::State& state) {
  cv::setNumThreads(1);
  const IclPair p = load_pair(30);
  DirectOdometry vo(p.cam, DirectOdometryOptions{});
  vo.start_keyframe(p.key_gray, p.key_depth, cv::Mat(), std::nullopt);
  for (auto _ : state) vo.start_keyframe(p.key_gray, p.key_depth, cv::Mat(), SE3());
}
BENCHMARK(BM_DirectOdometry_NewKeyframe)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
