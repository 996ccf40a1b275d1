// Ground segmentation: speed (Google Benchmark) and, with --eval, the floor
// IoU of the classical backend on the three real sets:
//   bench_segment --eval [--config segment.yaml] [--overlays DIR] [--no-prior]
//                 [--max-frames N]
// prints one line per set (corridor samples, ICL kt3, TUM fr3/cabinet).
#include <benchmark/benchmark.h>

#include <cstring>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "popslam/core/yaml_config.h"
#include "popslam/segment/ground_segmenter.h"
#include "popslam/segment/segmentation_eval.h"

using namespace popslam;

namespace {
const std::string kData = POPSLAM_SHARED_DIR "/data/";

int run_eval(const std::string& overlays, bool prior, int max_frames, const std::string& config) {
  SegmentOptions opt;  // classical, documented defaults
  load_options(config, opt);  // a segment options YAML (no-op when empty)
  auto seg = make_ground_segmenter(opt);
  DepthGtOptions dg;
  dg.pose_prior = prior;
  dg.max_frames = max_frames;
  struct Set {
    std::string name;
    std::vector<SegmentationSample> samples;
  };
  std::vector<Set> sets;
  sets.push_back({"corridor_samples", load_labelled_samples(kData + "popup_corridor_samples")});
  sets.push_back({"icl_office_kt3", load_depth_gt_samples(kData + "icl_office_kt3", dg)});
  sets.push_back({"tum_fr3_cabinet", load_depth_gt_samples(kData + "tum_fr3_cabinet_keyframes", dg)});
  std::cout << "set                 frames  mean_IoU  median  min    prec   recall  failed  ms/frame\n";
  for (const auto& s : sets) {
    const SegmentationScore sc = evaluate_segmentation(*seg, s.samples, s.name);
    std::printf("%-18s  %6zu  %8.3f  %6.3f  %5.3f  %5.3f  %6.3f  %6d  %8.2f\n", s.name.c_str(), sc.frames.size(),
                sc.mean_iou, sc.median_iou, sc.min_iou, sc.mean_precision, sc.mean_recall, sc.n_failed, sc.mean_ms);
    if (!overlays.empty()) {
      std::filesystem::create_directories(overlays);
      for (size_t i = 0; i < s.samples.size(); ++i) {
        const auto& smp = s.samples[i];
        const SegmentationResult r = seg->segment(smp.bgr, smp.hints);
        cv::Mat ov = draw_segmentation_overlay(smp.bgr, r.mask, smp.gt, smp.valid);
        cv::putText(ov, smp.name + " IoU " + std::to_string(sc.frames[i].iou).substr(0, 5), {10, 25},
                    cv::FONT_HERSHEY_SIMPLEX, 0.7, {255, 255, 255}, 2);
        cv::imwrite(overlays + "/" + s.name + "_" + smp.name + ".png", ov);
      }
    }
  }
  return 0;
}

void BM_ClassicalSegment(benchmark::State& st, bool prior) {
  cv::setNumThreads(1);
  static const auto samples = [] {
    DepthGtOptions dg;
    dg.max_frames = 8;
    return load_depth_gt_samples(kData + "tum_fr3_cabinet_keyframes", dg);
  }();
  auto seg = make_ground_segmenter(SegmentOptions{});
  size_t i = 0;
  for (auto _ : st) {
    SegmentationHints h = samples[i % samples.size()].hints;
    if (!prior) h.T_world_cam.reset();
    benchmark::DoNotOptimize(seg->segment(samples[i % samples.size()].bgr, h));
    ++i;
  }
}
BENCHMARK_CAPTURE(BM_ClassicalSegment, with_horizon, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ClassicalSegment, no_prior, false)->Unit(benchmark::kMillisecond);
}  // namespace

int main(int argc, char** argv) {
  std::string overlays, config;
  bool eval = false, prior = true;
  int max_frames = 0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--eval")) eval = true;
    else if (!std::strcmp(argv[i], "--no-prior")) prior = false;
    else if (!std::strcmp(argv[i], "--overlays") && i + 1 < argc) overlays = argv[++i];
    else if (!std::strcmp(argv[i], "--config") && i + 1 < argc) config = argv[++i];
    else if (!std::strcmp(argv[i], "--max-frames") && i + 1 < argc) max_frames = std::atoi(argv[++i]);
  }
  if (eval) {
    try {
      return run_eval(overlays, prior, max_frames, config);
    } catch (const std::exception& e) {
      std::cerr << "bench_segment: " << e.what() << "\n";
      return 2;
    }
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
