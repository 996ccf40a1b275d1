// Ground segmentation: speed (Google Benchmark) and, with --eval, the floor
// IoU of the classical backend on the three real sets:
//   bench_segment --eval [--config segment.yaml] [--overlays DIR] [--no-prior]
//                 [--max-frames N] [--frames] [--oracle] [--corridor-level] [--plain-gt]
// prints one line per set (corridor samples, ICL kt3, TUM fr3/cabinet) and
// per split: "tune" (the frames the classical defaults were chosen on: even
// frame indices of ICL/cabinet, corridor rgb_0050 and rgb_0115), "held" (the
// rest) and "all". --frames adds per-frame scores, --oracle the IoU of the
// best one-run-per-column mask (the ceiling of the classical model),
// --corridor-level gives the corridor samples a level camera 1 m above the
// floor (their documented setup) as the pose hint, --plain-gt scores ICL/TUM
// against the fused floor plane without the per-frame re-fit.
// BM_Backend compares the backends on one real 640x480 image (ICL kt3 frame
// 0), single-threaded: classical, the onnx teacher at 320x240 (with wall /
// ceiling classes), learned (network + guided upsampling; skipped until the
// shipped model exists) and the guided upsampling alone.
#include <benchmark/benchmark.h>

#include <cstring>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "popslam/core/yaml_config.h"
#include "popslam/eval/segmentation_eval.h"
#include "popslam/segment/class_upsampling.h"
#include "popslam/segment/ground_segmenter.h"
#include "popslam/segment/shipped_model.h"

using namespace popslam;

namespace {
const std::string kData = POPSLAM_SHARED_DIR "/data/";

// Tuning split (see the header): index parity for the sequences, the first
// two corridor samples.
bool in_tuning_split(const std::string& set, size_t i) { return set == "corridor_samples" ? i < 2 : i % 2 == 0; }

// Best mask with one run of rows per column from the image bottom: per column
// the start row maximising (GT floor below) - (non-floor below), over valid
// pixels.
cv::Mat column_run_oracle(const SegmentationSample& s) {
  cv::Mat m(s.gt.size(), CV_8UC1, cv::Scalar(0));
  for (int u = 0; u < m.cols; ++u) {
    int best = m.rows, acc = 0, best_acc = 0;
    for (int v = m.rows - 1; v >= 0; --v) {
      if (!s.valid.empty() && !s.valid.at<uchar>(v, u)) continue;
      acc += s.gt.at<uchar>(v, u) ? 1 : -1;
      if (acc > best_acc) best_acc = acc, best = v;
    }
    m(cv::Rect(u, best, 1, m.rows - best)).setTo(255);
  }
  return m;
}

int run_eval(const std::string& overlays, bool prior, int max_frames, const std::string& config, bool per_frame,
             bool oracle, bool corridor_level, bool refine_gt) {
  SegmentOptions opt;  // classical, documented defaults
  load_options(config, opt);  // a segment options YAML (no-op when empty)
  auto seg = make_ground_segmenter(opt);
  DepthGtOptions dg;
  dg.pose_prior = prior;
  dg.max_frames = max_frames;
  dg.refine_per_frame = refine_gt;
  struct Set {
    std::string name;
    std::vector<SegmentationSample> samples;
  };
  std::vector<Set> sets;
  sets.push_back({"corridor_samples", load_labelled_samples(kData + "popup_corridor_samples")});
  if (corridor_level) {
    // data/README.md: the corridor camera is "about 1 m above the floor,
    // roughly level"; intrinsics from there. A level pose is only a prior.
    Eigen::Matrix3d R;  // camera x right, y down, z forward -> world z up
    R << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    for (auto& smp : sets.back().samples) {
      smp.hints.camera = smp.bgr.rows == 512 ? Camera(371.975, 372.164, 315.632, 250.593, 640, 512)
                                             : Camera(570.3422, 570.3422, 319.5, 239.5, 640, 480);
      smp.hints.T_world_cam = SE3(Eigen::Quaterniond(R), Eigen::Vector3d(0, 0, 1.0));
    }
  }
  sets.push_back({"icl_office_kt3", load_depth_gt_samples(kData + "icl_office_kt3", dg)});
  sets.push_back({"tum_fr3_cabinet", load_depth_gt_samples(kData + "tum_fr3_cabinet_keyframes", dg)});
  std::cout << "set                split  frames  mean_IoU  median  min    prec   recall  failed  ms/frame\n";
  for (const auto& s : sets) {
    const SegmentationScore sc = evaluate_segmentation(*seg, s.samples, s.name);
    for (const char* split : {"tune", "held", "all"}) {
      const std::string sp = split;
      const SegmentationScore x = summarize_segmentation(sc.frames, s.name, [&](size_t i) {
        return sp == "all" || in_tuning_split(s.name, i) == (sp == "tune");
      });
      std::printf("%-18s %-5s  %6zu  %8.3f  %6.3f  %5.3f  %5.3f  %6.3f  %6d  %8.2f\n", s.name.c_str(), split,
                  x.frames.size(), x.mean_iou, x.median_iou, x.min_iou, x.mean_precision, x.mean_recall, x.n_failed,
                  sc.mean_ms);
    }
    if (oracle) {
      double sum = 0;
      for (const auto& smp : s.samples) sum += mask_iou(column_run_oracle(smp), smp.gt, smp.valid);
      std::printf("%-18s oracle(one run per column) mean IoU %.3f\n", s.name.c_str(), sum / s.samples.size());
    }
    if (per_frame)
      for (size_t i = 0; i < sc.frames.size(); ++i) {
        const auto& f = sc.frames[i];
        const auto& smp = s.samples[i];
        const double gt_frac = double(cv::countNonZero(smp.gt)) / smp.gt.total();
        std::printf("  %-22s %s IoU %.3f prec %.3f rec %.3f gt_floor %.3f\n", f.name.c_str(),
                    in_tuning_split(s.name, i) ? "T" : "H", f.iou, f.precision, f.recall, gt_frac);
      }
    if (!overlays.empty()) {
      std::filesystem::create_directories(overlays);
      for (size_t i = 0; i < s.samples.size(); ++i) {
        const auto& smp = s.samples[i];
        const SegmentationResult r = seg->segment(smp.bgr, smp.hints);
        cv::Mat ov = draw_segmentation_overlay(smp.bgr, r.mask, smp.gt, smp.valid);
        cv::putText(ov, smp.name + " IoU " + std::to_string(sc.frames[i].iou).substr(0, 5), {10, 25},
                    cv::FONT_HERSHEY_SIMPLEX, 0.7, {255, 255, 255}, 2);
        // Colour log-likelihood ratio (work resolution, grey = 0, white = floor-like).
        const ClassicalSegmentation cs =
            segment_floor_classical(smp.bgr, opt.classical, smp.hints.camera, smp.hints.T_world_cam);
        cv::Mat llr8;
        cs.llr.convertTo(llr8, CV_8U, 127.0 / opt.classical.llr_clip, 128);
        cv::resize(llr8, llr8, ov.size(), 0, 0, cv::INTER_NEAREST);
        cv::cvtColor(llr8, llr8, cv::COLOR_GRAY2BGR);
        cv::hconcat(ov, llr8, ov);
        cv::imwrite(overlays + "/" + s.name + "_" + smp.name + ".png", ov);
      }
    }
  }
  return 0;
}

void BM_ClassicalSegment(benchmark::State& st, bool prior, bool old_defaults = false) {
  cv::setNumThreads(1);
  static const auto samples = [] {
    DepthGtOptions dg;
    dg.max_frames = 8;
    return load_depth_gt_samples(kData + "tum_fr3_cabinet_keyframes", dg);
  }();
  SegmentOptions opt;
  if (old_defaults) {  // the method before issue 4: no behind-occluder blobs, one colour-model pass
    opt.classical.extra_min_area = 0;
    opt.classical.iterations = 1;
  }
  auto seg = make_ground_segmenter(opt);
  size_t i = 0;
  for (auto _ : st) {
    SegmentationHints h = samples[i % samples.size()].hints;
    if (!prior) h.T_world_cam.reset();
    benchmark::DoNotOptimize(seg->segment(samples[i % samples.size()].bgr, h));
    ++i;
  }
}
// The 640x480 image of BM_Backend (empty when /work/shared is absent).
const cv::Mat& backend_image() {
  static const cv::Mat img = cv::imread(kData + "icl_office_kt3/rgb/0.png", cv::IMREAD_COLOR);
  return img;
}

void BM_Backend(benchmark::State& st, SegmentBackend backend) {
  cv::setNumThreads(1);
  const cv::Mat& img = backend_image();
  if (img.empty()) return st.SkipWithError(("no " + kData + "icl_office_kt3/rgb/0.png").c_str());
  SegmentOptions opt;
  opt.backend = backend;
  if (backend == SegmentBackend::kOnnx) {  // the teacher as models/README.md states it
    opt.onnx.model = POPSLAM_SHARED_DIR "/models/ade20k_deeplabv3_mnv2/ade20k_deeplabv3_mnv2_320x240.onnx";
    opt.onnx.mean = opt.onnx.scale = {127.5, 127.5, 127.5};
    opt.onnx.floor_classes = {4, 29};
    opt.onnx.wall_classes = {1};
    opt.onnx.ceiling_classes = {6};
  }
  std::unique_ptr<GroundSegmenter> seg;
  try {
    seg = make_ground_segmenter(opt);
  } catch (const Error& e) {
    return st.SkipWithError(e.what());  // learned: no shipped model yet
  }
  for (auto _ : st) benchmark::DoNotOptimize(seg->segment(img));
}
BENCHMARK_CAPTURE(BM_Backend, classical, SegmentBackend::kClassical)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Backend, onnx_teacher_320x240, SegmentBackend::kOnnx)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Backend, learned, SegmentBackend::kLearned)->Unit(benchmark::kMillisecond);

// The learned backend's variants on the same image: network alone with
// either upsampling, and the colour-model fusion (its floor boundary comes
// from the classical DP on image edges, so bilinear suffices for the rest).
void BM_Learned(benchmark::State& st, ClassUpsampling up, LearnedFusion fusion) {
  cv::setNumThreads(1);
  const cv::Mat& img = backend_image();
  if (img.empty()) return st.SkipWithError(("no " + kData + "icl_office_kt3/rgb/0.png").c_str());
  SegmentOptions opt;
  opt.backend = SegmentBackend::kLearned;
  opt.learned.upsampling = up;
  opt.learned.fusion = fusion;
  std::unique_ptr<GroundSegmenter> seg;
  try {
    seg = make_ground_segmenter(opt);
  } catch (const Error& e) {
    return st.SkipWithError(e.what());
  }
  for (auto _ : st) benchmark::DoNotOptimize(seg->segment(img));
}
BENCHMARK_CAPTURE(BM_Learned, bilinear, ClassUpsampling::kBilinear, LearnedFusion::kNone)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Learned, guided, ClassUpsampling::kGuided, LearnedFusion::kNone)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Learned, bilinear_fusion, ClassUpsampling::kBilinear, LearnedFusion::kClassical)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Learned, guided_fusion, ClassUpsampling::kGuided, LearnedFusion::kClassical)
    ->Unit(benchmark::kMillisecond);

// 4 class maps 160x120 -> 640x480 (the learned backend's default radius and eps).
void BM_ClassUpsampling(benchmark::State& st, bool guided) {
  cv::setNumThreads(1);
  const cv::Mat& img = backend_image();
  if (img.empty()) return st.SkipWithError(("no " + kData + "icl_office_kt3/rgb/0.png").c_str());
  std::vector<cv::Mat> low(4);
  for (auto& m : low) {
    m.create(120, 160, CV_32F);
    cv::randu(m, 0.f, 1.f);
  }
  const LearnedSegmenterOptions o;
  for (auto _ : st)
    benchmark::DoNotOptimize(guided ? upsample_guided(low, img, o.guided_radius, o.guided_eps)
                                    : upsample_bilinear(low, img.size()));
}
BENCHMARK_CAPTURE(BM_ClassUpsampling, guided, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ClassUpsampling, bilinear, false)->Unit(benchmark::kMillisecond);

BENCHMARK_CAPTURE(BM_ClassicalSegment, with_horizon, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ClassicalSegment, no_prior, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ClassicalSegment, with_horizon_old_defaults, true, true)->Unit(benchmark::kMillisecond);
}  // namespace

int main(int argc, char** argv) {
  std::string overlays, config;
  bool eval = false, prior = true, per_frame = false, oracle = false, corridor_level = false, refine_gt = true;
  int max_frames = 0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--eval")) eval = true;
    else if (!std::strcmp(argv[i], "--no-prior")) prior = false;
    else if (!std::strcmp(argv[i], "--frames")) per_frame = true;
    else if (!std::strcmp(argv[i], "--oracle")) oracle = true;
    else if (!std::strcmp(argv[i], "--corridor-level")) corridor_level = true;
    else if (!std::strcmp(argv[i], "--plain-gt")) refine_gt = false;
    else if (!std::strcmp(argv[i], "--overlays") && i + 1 < argc) overlays = argv[++i];
    else if (!std::strcmp(argv[i], "--config") && i + 1 < argc) config = argv[++i];
    else if (!std::strcmp(argv[i], "--max-frames") && i + 1 < argc) max_frames = std::atoi(argv[++i]);
  }
  if (eval) {
    try {
      return run_eval(overlays, prior, max_frames, config, per_frame, oracle, corridor_level, refine_gt);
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
