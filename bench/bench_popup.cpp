// Speed of the single-image pop-up on a real 640x480 frame (TUM fr3/cabinet
// keyframe 10) with GT roll/pitch/height: the whole chain (classical
// segmentation, lines, edge selection, pop-up with dense depth and sigma) and
// its parts; re-pop-up of 300 planes (the SLAM's per-optimisation update).
#include <benchmark/benchmark.h>

#include <string>

#include "popslam/eval/gt_planes.h"
#include "popslam/io/calibration.h"
#include "popslam/io/floor_alignment.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/lines/edge_selection.h"
#include "popslam/lines/line_detector.h"
#include "popslam/popup/plane_render.h"
#include "popslam/popup/popup.h"
#include "popslam/popup/vanishing_points.h"
#include "popslam/segment/ceiling_segmentation.h"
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

// One cabinet frame through each line detector.
void BM_Lines(benchmark::State& st, LineMethod method) {
  const Frame& f = frame();
  LineDetectorOptions o;
  o.method = method;
  for (auto _ : st) benchmark::DoNotOptimize(detect_lines(f.rgb, o).size());
}
BENCHMARK_CAPTURE(BM_Lines, lsd, LineMethod::kLsd)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Lines, fld, LineMethod::kFld)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Lines, fld_ximgproc, LineMethod::kFldXimgproc)->Unit(benchmark::kMillisecond);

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

// Walls from the ceiling (docs/popup.md) on ICL office kt3 frame 21 with
// GT roll/pitch/height: the ceiling edge selection and the pop-up given a
// GT ceiling mask, and the classical ceiling segmentation.
struct IclFrame {
  Camera cam = load_camera("icl");
  cv::Mat rgb, floor_mask, ceiling_mask;
  SE3 T;
  LineSegments lines, floor_edges;
  IclFrame() {
    Sequence seq = read_sequence(std::string(POPSLAM_SHARED_DIR) + "/data/icl_office_kt3");
    to_standard_convention(cam, seq);
    const FloorAlignment fa = estimate_floor(seq, cam);
    const SequenceFrame& f = seq.frames[20];
    rgb = load_rgb(f.rgb_path);
    const cv::Mat gt = load_depth(f.depth_path, seq.depth_scale);
    T = fa.T_floor_world * *f.T_world_cam_gt;
    floor_mask = gt_floor_mask(gt, cam, *f.T_world_cam_gt, fa.floor_world);
    ceiling_mask = gt_floor_mask(gt, cam, T, Plane(Eigen::Vector4d(0, 0, 1, -fa.ceiling_height.value_or(2.4))), 0.01);
    lines = detect_lines(rgb);
    const Eigen::Vector3d vvp = vertical_vanishing_point(cam, T);
    floor_edges = select_ground_edges(lines, floor_mask, {}, &vvp).edges;
  }
};
const IclFrame& icl_frame() {
  static const IclFrame f;
  return f;
}

void BM_CeilingEdgesAndPopUp(benchmark::State& st) {
  const IclFrame& f = icl_frame();
  const Eigen::Vector3d vvp = vertical_vanishing_point(f.cam, f.T);
  PopupOptions po;
  po.compute_sigma = false;
  PopupModel m;
  int walls = 0;
  for (auto _ : st) {
    // With the image: walls from the ceiling grow down to the furniture.
    CeilingEvidence ce{f.ceiling_mask, select_ceiling_edges(f.lines, f.ceiling_mask, {}, &vvp).edges, 0.0, f.rgb};
    pop_up_into(f.cam, f.T, f.floor_edges, f.floor_mask, po, m, f.lines, nullptr, &ce);
    benchmark::DoNotOptimize(m.depth.data);
  }
  for (const auto& p : m.planes) walls += p.label == PlaneLabel::kWall && p.good;
  st.counters["walls"] = walls;
}
BENCHMARK(BM_CeilingEdgesAndPopUp)->Unit(benchmark::kMillisecond);

// The same frame without the ceiling: the difference is the ceiling's cost.
void BM_FloorOnlyPopUp(benchmark::State& st) {
  const IclFrame& f = icl_frame();
  PopupOptions po;
  po.compute_sigma = false;
  PopupModel m;
  for (auto _ : st) {
    pop_up_into(f.cam, f.T, f.floor_edges, f.floor_mask, po, m, f.lines);
    benchmark::DoNotOptimize(m.depth.data);
  }
}
BENCHMARK(BM_FloorOnlyPopUp)->Unit(benchmark::kMillisecond);

void BM_CeilingClassicalSegmentation(benchmark::State& st) {
  const IclFrame& f = icl_frame();
  const auto seg = make_ground_segmenter(SegmentOptions{});  // classical
  SegmentationHints h;
  h.camera = f.cam;
  h.T_world_cam = f.T;
  for (auto _ : st) benchmark::DoNotOptimize(segment_ceiling(*seg, f.rgb, h).mask.data);
}
BENCHMARK(BM_CeilingClassicalSegmentation)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
