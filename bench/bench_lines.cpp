// Line detection + ground edge selection on the real corridor samples
// (640x480/512). Paper Sec. VI: 13.2 ms for this stage; target <= 3 ms.
// fld (written here) and fld_ximgproc give the same segments.
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "popslam/lines/edge_selection.h"
#include "popslam/lines/line_detector.h"

using namespace popslam;

namespace {
struct Sample {
  cv::Mat gray, mask;
};
const Sample& sample(int i) {
  static const std::vector<Sample> s = [] {
    std::vector<Sample> v;
    for (const char* id : {"0050", "0115", "0185", "0700"}) {
      const std::string d = POPSLAM_SHARED_DIR "/data/popup_corridor_samples/";
      Sample x;
      x.gray = cv::imread(d + "rgb_" + id + ".png", cv::IMREAD_GRAYSCALE);
      x.mask = cv::imread(d + "label_" + id + ".png", cv::IMREAD_GRAYSCALE);
      v.push_back(x);
    }
    return v;
  }();
  return s[i % s.size()];
}

void BM_DetectLines(benchmark::State& st, LineMethod method) {
  cv::setNumThreads(1);
  LineDetectorOptions opt;
  opt.method = method;
  int i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(detect_lines(sample(i++).gray, opt));
}

void BM_SelectEdges(benchmark::State& st) {
  cv::setNumThreads(1);
  std::vector<LineSegments> lines;
  for (int i = 0; i < 4; ++i) lines.push_back(detect_lines(sample(i).gray));
  int i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(select_ground_edges(lines[i % 4], sample(i).mask));
    ++i;
  }
}

void BM_DetectAndSelect(benchmark::State& st, LineMethod method) {
  cv::setNumThreads(1);
  LineDetectorOptions opt;
  opt.method = method;
  int i = 0;
  for (auto _ : st) {
    const Sample& s = sample(i++);
    benchmark::DoNotOptimize(select_ground_edges(detect_lines(s.gray, opt), s.mask));
  }
}
// FLD only in the band around the ground boundary (where I_close can hold).
// Slower than the full image with ximgproc's FLD (the band covers most of
// the image and xi is extracted twice); with the FLD written here it is
// 1.78 vs 2.10 ms (2026-12-18). The SLAM needs the whole image's lines for
// the vanishing points and object tops, so it does not use the band.
void BM_DetectAndSelectRoi(benchmark::State& st) {
  cv::setNumThreads(1);
  const EdgeSelectionOptions eo;
  int i = 0;
  for (auto _ : st) {
    const Sample& s = sample(i++);
    const cv::Rect roi = boundary_roi(ground_boundary_curve(s.mask, eo.closing_kernel, eo.curve_border_px),
                                      s.gray.size(), eo.close_px);
    benchmark::DoNotOptimize(select_ground_edges(detect_lines(s.gray, {}, roi), s.mask, eo));
  }
}
}  // namespace

BENCHMARK(BM_DetectAndSelectRoi)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DetectLines, lsd, LineMethod::kLsd)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DetectLines, fld, LineMethod::kFld)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DetectLines, fld_ximgproc, LineMethod::kFldXimgproc)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SelectEdges)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DetectAndSelect, lsd, LineMethod::kLsd)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DetectAndSelect, fld, LineMethod::kFld)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DetectAndSelect, fld_ximgproc, LineMethod::kFldXimgproc)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
