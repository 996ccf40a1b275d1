// Speed of one SLAM keyframe (segmentation, lines + edges, pop-up,
// association, optimisation) on real data, one core: TUM fr3/cabinet
// keyframes with the classical segmenter, started from the GT first pose.
// Issue 5 target: the whole keyframe <= 15 ms (paper: 49.4 ms with a GPU).
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include "popslam/io/calibration.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/pipeline/slam_system.h"

using namespace popslam;

static void BM_SlamKeyframe_Cabinet(benchmark::State& state, const std::string& line_method, int skip_keyframes) {
  cv::setNumThreads(1);  // one core, as the target states
  const std::string dir = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";
  Camera cam = load_camera("tum-fr3");
  Sequence seq = read_sequence(dir);
  std::vector<FrameInput> frames;
  for (const auto& f : seq.frames) frames.push_back({f.timestamp, f.stem(), load_rgb(f.rgb_path), {}, f.T_world_cam_gt, {}});
  SlamOptions opt;
  opt.init = "gt";
  opt.lines.method = line_method;
  opt.odometry_skip_keyframes = skip_keyframes;
  std::size_t i = 0;
  std::unique_ptr<SlamSystem> slam;
  double total = 0;
  int n = 0;
  for (auto _ : state) {
    if (!slam || i == frames.size()) {
      state.PauseTiming();
      slam = std::make_unique<SlamSystem>(cam, opt);
      i = 0;
      state.ResumeTiming();
    }
    const KeyframeResult r = slam->process(frames[i++]);
    total += r.ms_total;
    ++n;
    benchmark::DoNotOptimize(r.T_world_cam);
  }
  state.counters["ms_per_keyframe"] = n ? total / n : 0;
}
// fld_ximgproc gives the same segments as fld (so the same keyframes): the
// pair shows what the detector written here saves per keyframe; no_skip
// what the second odometry factor (odometry_skip_keyframes) costs.
BENCHMARK_CAPTURE(BM_SlamKeyframe_Cabinet, fld, std::string("fld"), 1)->Unit(benchmark::kMillisecond)->Iterations(58);
BENCHMARK_CAPTURE(BM_SlamKeyframe_Cabinet, fld_ximgproc, std::string("fld_ximgproc"), 1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(58);
BENCHMARK_CAPTURE(BM_SlamKeyframe_Cabinet, fld_no_skip, std::string("fld"), 0)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(58);

BENCHMARK_MAIN();
