// Synthetic renderer throughput on one core (issue: >= 100 frames/s at
// 640x480 without anti-aliasing, >= 25 frames/s with 2x2).
// Run: build/bench/bench_synth   (frames/s is the items_per_second column)
#include <benchmark/benchmark.h>

#include "popslam/synth/segmentation_samples.h"
#include "popslam/synth/synth_sequence.h"

using namespace popslam::synth;

namespace {

void render_bench(benchmark::State& state, const char* preset, int samples, bool effects) {
  const Scene scene = preset_scene(preset);
  TrajectoryOptions to;
  to.frames = 120;
  const popslam::Trajectory traj = generate_trajectory(scene, to);
  RenderOptions ro;
  ro.samples = samples;
  if (!effects) ro = ro.clean();
  const Renderer r(compile_scene(scene), ro);
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i % traj.size();
    RenderedFrame f = r.render(traj[k].T_world_cam, traj[k].t, static_cast<int>(k), k ? &traj[k - 1].T_world_cam : nullptr);
    benchmark::DoNotOptimize(f.rgb.data);
    ++i;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

void BM_Render_Corridor_NoAA(benchmark::State& s) { render_bench(s, "corridor", 1, true); }
void BM_Render_Corridor_AA2(benchmark::State& s) { render_bench(s, "corridor", 2, true); }
void BM_Render_Loop60_NoAA(benchmark::State& s) { render_bench(s, "loop60", 1, true); }
void BM_Render_Loop60_AA2(benchmark::State& s) { render_bench(s, "loop60", 2, true); }
void BM_Render_Office_AA2(benchmark::State& s) { render_bench(s, "office", 2, true); }
void BM_Render_Loop60_AA2_MotionBlurOff_Clean(benchmark::State& s) { render_bench(s, "loop60", 2, false); }

void BM_Geometry_Loop60(benchmark::State& state) {
  const Scene scene = preset_scene("loop60");
  TrajectoryOptions to;
  to.frames = 120;
  const popslam::Trajectory traj = generate_trajectory(scene, to);
  const Renderer r(compile_scene(scene), RenderOptions());
  std::size_t i = 0;
  for (auto _ : state) {
    RenderedFrame f = r.render_geometry(traj[i++ % traj.size()].T_world_cam);
    benchmark::DoNotOptimize(f.depth.data);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

// Segmentation training samples at 320x240, 2x2 AA (synth-segment's default):
// scene building every 4 samples, rejected views, auto exposure and the final
// render included, PNG writing not. samples/s = items_per_second.
void BM_SegmentSamples_320x240(benchmark::State& state) {
  SegmentationSampleOptions opt;
  opt.seed = 7;
  SegmentTrainingSampler sampler(opt);
  int id = 0;
  for (auto _ : state) {
    SegmentTrainingSample s = sampler.sample(id++);
    benchmark::DoNotOptimize(s.rgb.data);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

}  // namespace

BENCHMARK(BM_Render_Corridor_NoAA)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render_Corridor_AA2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render_Loop60_NoAA)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render_Loop60_AA2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render_Office_AA2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render_Loop60_AA2_MotionBlurOff_Clean)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Geometry_Loop60)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SegmentSamples_320x240)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK_MAIN();
