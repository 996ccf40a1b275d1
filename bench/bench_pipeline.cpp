// Speed of one SLAM keyframe (segmentation, lines + edges, pop-up,
// association, optimisation; each stage's mean a counter) on real data, one core: TUM fr3/cabinet
// keyframes with the classical segmenter, started from the GT first pose.
// Issue 5 target: the whole keyframe <= 15 ms (paper: 49.4 ms with a GPU).
#include <benchmark/benchmark.h>

#include <map>
#include <opencv2/core.hpp>
#include <string>

#include "popslam/io/calibration.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/pipeline/slam_system.h"

using namespace popslam;

static void BM_SlamKeyframe_Cabinet(benchmark::State& state, LineMethod line_method, int skip_keyframes) {
  cv::setNumThreads(1);  // one core, as the target states
  const std::string dir = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";
  Camera cam = load_camera("tum-fr3");
  Sequence seq = read_sequence(dir);
  std::vector<FrameInput> frames;
  for (const auto& f : seq.frames) frames.push_back({f.timestamp, f.stem(), load_rgb(f.rgb_path), {}, f.T_world_cam_gt, {}});
  SlamOptions opt;
  opt.start.from = StartMode::kGroundTruth;
  opt.lines.method = line_method;
  opt.odometry.skip_keyframes = skip_keyframes;
  std::size_t i = 0;
  std::unique_ptr<SlamSystem> slam;
  // Per-stage means: where the 15 ms budget goes.
  std::map<std::string, double> stage_ms;
  int n = 0;
  for (auto _ : state) {
    if (!slam || i == frames.size()) {
      state.PauseTiming();
      slam = std::make_unique<SlamSystem>(cam, opt);
      i = 0;
      state.ResumeTiming();
    }
    const KeyframeResult r = slam->process(frames[i++]);
    stage_ms["ms_per_keyframe"] += r.ms_total;
    stage_ms["odometry"] += r.ms_odometry;
    stage_ms["segmentation"] += r.ms_segmentation;
    stage_ms["lines_edges"] += r.ms_lines_edges;
    stage_ms["popup"] += r.ms_popup;
    stage_ms["association"] += r.ms_association;
    stage_ms["optimisation"] += r.ms_optimisation;
    ++n;
    benchmark::DoNotOptimize(r.T_world_cam);
  }
  for (const auto& [name, ms] : stage_ms) state.counters[name] = n ? ms / n : 0;
}
// fld_ximgproc gives the same segments as fld (so the same keyframes): the
// pair shows what the detector written here saves per keyframe; no_skip
// what the second odometry factor (odometry.skip_keyframes) costs.
BENCHMARK_CAPTURE(BM_SlamKeyframe_Cabinet, fld, LineMethod::kFld, 1)->Unit(benchmark::kMillisecond)->Iterations(58);
BENCHMARK_CAPTURE(BM_SlamKeyframe_Cabinet, fld_ximgproc, LineMethod::kFldXimgproc, 1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(58);
BENCHMARK_CAPTURE(BM_SlamKeyframe_Cabinet, fld_no_skip, LineMethod::kFld, 0)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(58);

BENCHMARK_MAIN();
