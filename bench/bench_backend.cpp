// Back-end speed (docs/backend.md): per-keyframe association + incremental
// optimisation at growing graph sizes on a generated long corridor, and the
// batch solve. One core (Ceres num_threads = 1).
//
//   build-<you>/bench/bench_backend --benchmark_counters_tabular=true
//
// BM_KeyframeUpdate/N: the graph is first grown to N keyframes (untimed),
// then each iteration is one more keyframe: add the pose (constant-velocity
// odometry, here the simulator's noisy odometry), associate its plane
// measurements, add the factors, optimize_incremental(). "Association" is a
// brute-force scan of every alive landmark per measurement computing the
// angle and distance metrics of mapping/ (O(planes)); the match itself is
// taken from the simulator so every size sees the same graph.
// BM_BatchSolve/N: optimize_batch() on the graph after N incremental updates
// (the loop-closure / end-of-run solve).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>

#include "popslam/backend/corridor_sim.h"
#include "popslam/backend/plane_graph.h"

namespace popslam {
namespace {

constexpr int kTimedKeyframes = 40;

CorridorOptions corridor(int keyframes) {
  CorridorOptions co;
  co.keyframes = keyframes;
  co.spacing = 0.2;
  co.segment_length = 1.5;  // 2 landmarks per 1.5 m + a door face per 4 m
  co.face_every = 4.0;
  co.end_wall = false;      // a long corridor: the end is not in view
  co.measurement_noise = 1.0;
  co.seed = 7;
  return co;
}

struct Feeder {
  const CorridorData& d;
  const CorridorOptions& co;
  PlaneNoiseOptions noise;
  std::vector<PlaneId> ids;
  double assoc_sink = 0;

  Feeder(const CorridorData& data, const CorridorOptions& opt) : d(data), co(opt), ids(data.true_planes.size(), -1) {}

  void add_keyframe(PlaneGraph& g, int k) {
    const SE3 pred = k == 0 ? d.true_poses[0] : g.pose(k - 1) * d.odometry[k];
    const PoseId p = g.add_pose(pred, 0.1 * k);
    if (k == 0)
      g.add_pose_prior(p, pred, pose_sqrt_information(Eigen::Vector3d::Constant(1e-3), Eigen::Vector3d::Constant(1e-3)));
    else
      g.add_odometry(p - 1, p, d.odometry[k],
                     pose_sqrt_information(Eigen::Vector3d::Constant(co.odom_sigma_xyz),
                                           Eigen::Vector3d::Constant(co.odom_sigma_rpy_deg * M_PI / 180)));
    for (const CorridorObservation& ob : d.observations[k]) {
      const Plane pw = ob.z_cam.transformed_from(pred);
      // Association metrics against every alive landmark of the same label.
      double best = 1e9;
      for (PlaneId j = 0; j < g.num_planes(); ++j) {
        if (!g.is_alive(j) || g.label(j) != d.labels[ob.plane]) continue;
        const Plane& L = g.plane(j);
        const double angle = std::acos(std::min(1.0, std::abs(L.normal().dot(pw.normal()))));
        const double dist = std::abs(L.signed_distance(-pw.offset() * pw.normal()));
        best = std::min(best, angle + 0.25 * dist);
      }
      assoc_sink += best;
      if (ids[ob.plane] < 0) {
        ids[ob.plane] = g.add_plane(pw, d.labels[ob.plane]);
        if (d.labels[ob.plane] == PlaneLabel::kGround) g.add_ground_prior(ids[ob.plane], 1e-3, 1e-3);
      }
      g.add_plane_measurement(p, ids[ob.plane], ob.z_cam,
                              plane_sqrt_information(ob.z_cam, ob.distance, noise, PlaneErrorModel::kQuaternion));
    }
  }
};

void BM_KeyframeUpdate(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  const CorridorOptions co = corridor(N + kTimedKeyframes + 1);
  const CorridorData d = make_corridor(co);
  PlaneGraph g;
  Feeder f(d, co);
  for (int k = 0; k < N; ++k) {
    f.add_keyframe(g, k);
    g.optimize_incremental();
  }
  int k = N;
  double cpu_sum = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    f.add_keyframe(g, k++);
    const SolveSummary s = g.optimize_incremental();
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    cpu_sum += s.cpu_ms;
    if (k >= co.keyframes) state.SkipWithError("ran out of keyframes");
  }
  const GraphStats st = g.stats();
  state.counters["poses"] = st.poses;
  state.counters["planes"] = st.planes;
  state.counters["factors"] = st.factors;
  state.counters["solve_cpu_ms"] = cpu_sum / state.iterations();
  state.counters["underconstr"] = st.underconstrained_keyframes;
  benchmark::DoNotOptimize(f.assoc_sink);
}
BENCHMARK(BM_KeyframeUpdate)->Arg(100)->Arg(300)->Arg(1000)->Iterations(kTimedKeyframes)->UseManualTime()
    ->Unit(benchmark::kMillisecond);

void BM_BatchSolve(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  const CorridorOptions co = corridor(N);
  const CorridorData d = make_corridor(co);
  double iters = 0;
  for (auto _ : state) {
    state.PauseTiming();
    PlaneGraph g;
    Feeder f(d, co);
    for (int k = 0; k < N; ++k) {
      f.add_keyframe(g, k);
      g.optimize_incremental();
    }
    state.ResumeTiming();
    const SolveSummary s = g.optimize_batch();
    iters += s.iterations;
    benchmark::DoNotOptimize(s.final_cost);
    state.counters["factors"] = g.stats().factors;
  }
  state.counters["iterations"] = iters / state.iterations();
}
BENCHMARK(BM_BatchSolve)->Arg(100)->Arg(300)->Arg(1000)->Iterations(2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace popslam

BENCHMARK_MAIN();
