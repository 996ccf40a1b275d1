// Speed of the single-image pop-up on a real 640x480 frame (TUM fr3/cabinet
// keyframe 10) with GT roll/pitch/height: the whole chain (classical
// segmentation, lines, edge selection, pop-up with dense depth and sigma) and
// its parts; re-pop-up of 300 planes (the SLAM's per-optimisation update).
#include <benchmark/benchmark.h>

#include <string>

#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/lines/edge_selection.h"
#include "popslam/lines/line_detector.h"
#include "popslam/popup/plane_render.h"
#include "popslam/popup/popup.h"
#include "popslam/popup/vanishing_points.h"
#include "popslam/segment/classical_segmenter.h"

namespace {

using namespace popslam;

struct Frame {
  Camera cam{535.4, 539.2, 320.1, 247.6, 640, 480};
  cv::Mat rgb;
  SE3 T;
  Frame() {
    const std::string dir = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";
    Sequence seq = read_sequence(dir);
    rgb = load_rgb(seq.frames[10].rgb_path);
    T = *seq.frames[10].T_world_cam_gt;  // ground-aligned world (README)
  }
};
const Frame& frame() {
  static const Frame f;  // read-only after construction
  return f;
}

void BM_PopupFullChain(benchmark::State& st) {
  const Frame& f = frame();
  PopupOptions po;
  po.compute_sigma = st.range(0) != 0;
  PopupModel m;
  for (auto _ : st) {
    const auto seg = segment_floor_classical(f.rgb, ClassicalSegmenterOptions{}, f.cam, f.T);
    const auto lines = detect_lines(f.rgb);
    const auto sel = select_ground_edges(lines, seg.mask);
    pop_up_into(f.cam, f.T, sel.edges, seg.mask, po, m);  // buffers reused as a SLAM loop would
    benchmark::DoNotOptimize(m.depth.data);
  }
}
BENCHMARK(BM_PopupFullChain)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

void BM_ClassicalSegmentation(benchmark::State& st) {
  const Frame& f = frame();
  for (auto _ : st) benchmark::DoNotOptimize(segment_floor_classical(f.rgb, ClassicalSegmenterOptions{}, f.cam, f.T).mask.data);
}
BENCHMARK(BM_ClassicalSegmentation)->Unit(benchmark::kMillisecond);

void BM_LinesLsd(benchmark::State& st) {
  const Frame& f = frame();
  for (auto _ : st) benchmark::DoNotOptimize(detect_lines(f.rgb).size());
}
BENCHMARK(BM_LinesLsd)->Unit(benchmark::kMillisecond);

void BM_LinesFld(benchmark::State& st) {
  const Frame& f = frame();
  LineDetectorOptions o;
  o.method = "fld";
  for (auto _ : st) benchmark::DoNotOptimize(detect_lines(f.rgb, o).size());
}
BENCHMARK(BM_LinesFld)->Unit(benchmark::kMillisecond);

void BM_PopUpDense(benchmark::State& st) {
  const Frame& f = frame();
  const auto seg = segment_floor_classical(f.rgb, ClassicalSegmenterOptions{}, f.cam, f.T);
  const auto sel = select_ground_edges(detect_lines(f.rgb), seg.mask);
  PopupOptions po;
  po.compute_sigma = st.range(0) != 0;
  PopupModel m;
  for (auto _ : st) {
    pop_up_into(f.cam, f.T, sel.edges, seg.mask, po, m);
    benchmark::DoNotOptimize(m.depth.data);
  }
  st.counters["edges"] = static_cast<double>(sel.edges.size());
}
BENCHMARK(BM_PopUpDense)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

void BM_RePopUp300(benchmark::State& st) {
  const Camera cam(535.4, 539.2, 320.1, 247.6, 640, 480);
  std::vector<PoppedPlane> planes;
  for (int i = 0; i < 300; ++i) {
    PoppedPlane p;
    p.label = PlaneLabel::kWall;
    p.ground_edge = LineSegment{{20.0 + i, 300.0 + (i % 50)}, {300.0 + i, 310.0 + (i % 30)}};
    planes.push_back(p);
  }
  const SE3 T2 = pose_from_roll_pitch_height(0.03, 0.21, 1.05);
  for (auto _ : st) benchmark::DoNotOptimize(re_pop_up(planes, cam, T2).data());
}
BENCHMARK(BM_RePopUp300)->Unit(benchmark::kMicrosecond);

void BM_VanishingPoints(benchmark::State& st) {
  const Frame& f = frame();
  const auto lines = detect_lines(f.rgb);
  for (auto _ : st) benchmark::DoNotOptimize(estimate_manhattan_rotation(f.cam, lines).ok);
}
BENCHMARK(BM_VanishingPoints)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
