// Feature odometry (odometry/feature_odometry.h) on TUM fr3/cabinet keyframe
// pairs, one core: ORB extraction and matching + PnP, per keyframe.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <array>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <string>

#include <opencv2/imgproc.hpp>

#include "popslam/io/calibration.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/odometry/feature_matching.h"
#include "popslam/odometry/feature_odometry.h"
#include "popslam/odometry/p3p.h"
#include "popslam/odometry/photometric_alignment.h"

using namespace popslam;

namespace {

struct Pair {
  cv::Mat a, b, depth_a;
  SE3 T_ba;  // ground truth, T_cam_b_cam_a
};
const std::vector<Pair>& pairs() {
  static const std::vector<Pair> p = [] {
    const Sequence seq = read_sequence(POPSLAM_SHARED_DIR "/data/tum_fr3_cabinet_keyframes");
    std::vector<Pair> v;
    for (std::size_t k = 0; k + 1 < seq.frames.size(); k += 6)
      v.push_back({load_rgb(seq.frames[k].rgb_path), load_rgb(seq.frames[k + 1].rgb_path),
                   load_depth(seq.frames[k].depth_path),
                   seq.frames[k + 1].T_world_cam_gt->inverse() * *seq.frames[k].T_world_cam_gt});
    return v;
  }();
  return p;
}

std::vector<double> depths(const FeatureFrame& f, const cv::Mat& d) {
  std::vector<double> z(f.points.size(), 0.0);
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = d.at<float>(cvRound(f.points[i].y), cvRound(f.points[i].x));
  return z;
}

void BM_ExtractFeatures(benchmark::State& st) {
  cv::setNumThreads(1);
  FeatureOdometryOptions opt;
  opt.max_features = static_cast<int>(st.range(0));
  std::size_t i = 0, n = 0;
  for (auto _ : st) {
    const FeatureFrame f = extract_features(pairs()[i++ % pairs().size()].a, opt);
    n += f.points.size();
  }
  st.counters["keypoints"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kAvgIterations);
}

void BM_MatchAndPnP(benchmark::State& st, PnpMethod pnp, bool by_projection = true) {
  cv::setNumThreads(1);
  FeatureOdometryOptions opt;
  opt.max_features = static_cast<int>(st.range(0));
  opt.pnp = pnp;
  if (!by_projection) opt.guided_radius_px = 0;  // descriptor matches only
  const Camera cam = load_camera("tum-fr3");
  std::vector<std::pair<FeatureFrame, FeatureFrame>> ff;
  std::vector<std::vector<double>> z;
  for (const Pair& p : pairs()) {
    ff.emplace_back(extract_features(p.a, opt), extract_features(p.b, opt));
    z.push_back(depths(ff.back().first, p.depth_a));
  }
  std::size_t i = 0;
  double ok = 0;
  for (auto _ : st) {
    const std::size_t k = i++ % ff.size();
    ok += estimate_odometry(cam, ff[k].first, z[k], ff[k].second, opt).ok;
  }
  st.counters["ok"] = benchmark::Counter(ok, benchmark::Counter::kAvgIterations);
}

void BM_Match(benchmark::State& st, MatchKernel kernel) {
  if (!match_kernel_available(kernel)) {
    st.SkipWithError("this CPU cannot run the kernel");
    return;
  }
  FeatureOdometryOptions opt;
  opt.max_features = static_cast<int>(st.range(0));
  std::vector<std::pair<FeatureFrame, FeatureFrame>> ff;
  for (const Pair& p : pairs()) ff.emplace_back(extract_features(p.a, opt), extract_features(p.b, opt));
  std::size_t i = 0;
  double n = 0;
  for (auto _ : st) {
    const std::size_t k = i++ % ff.size();
    n += static_cast<double>(match_features(ff[k].first, ff[k].second, opt, kernel).size());
  }
  st.counters["matches"] = benchmark::Counter(n, benchmark::Counter::kAvgIterations);
}

// Direct alignment (the SLAM's odometry.photometric) on the same pairs with
// their GT depth, from the true rotation and no translation (what the
// vanishing points give the SLAM); counters: LM iterations, results ok.
// Args: finest level aligned, points per level.
void BM_PhotometricAlign(benchmark::State& st) {
  cv::setNumThreads(1);
  const Camera cam = load_camera("tum-fr3");
  std::vector<std::pair<cv::Mat, cv::Mat>> grey;
  for (const Pair& p : pairs()) {
    cv::Mat a, b;
    cv::cvtColor(p.a, a, cv::COLOR_BGR2GRAY);
    cv::cvtColor(p.b, b, cv::COLOR_BGR2GRAY);
    grey.emplace_back(a, b);
  }
  PhotometricAligner aligner;
  PhotometricAlignmentOptions opt;
  opt.finest_level = static_cast<int>(st.range(0));
  opt.max_points = static_cast<int>(st.range(1));
  std::size_t i = 0;
  double iterations = 0, ok = 0;
  for (auto _ : st) {
    const std::size_t k = i++ % grey.size();
    const SE3 start(Eigen::Matrix3d(pairs()[k].T_ba.rotation()), Eigen::Vector3d::Zero());
    const PhotometricAlignmentResult r = aligner.align(cam, grey[k].first, pairs()[k].depth_a, grey[k].second, start, opt);
    iterations += r.iterations;
    ok += r.ok;
  }
  st.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  st.counters["ok"] = benchmark::Counter(ok, benchmark::Counter::kAvgIterations);
}

// The minimal solver of the PnP RANSAC on random three-point problems:
// Lambda Twist (odometry/p3p.h) against cv::solveP3P (AP3P) with the
// conversions pnp_ransac needs (Rodrigues to a rotation matrix).
std::vector<std::pair<std::array<Eigen::Vector3d, 3>, std::array<Eigen::Vector3d, 3>>> p3p_problems() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<std::pair<std::array<Eigen::Vector3d, 3>, std::array<Eigen::Vector3d, 3>>> out;
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Matrix3d R =
        Eigen::Quaterniond(Eigen::Vector4d(U(rng), U(rng), U(rng), U(rng)).normalized()).toRotationMatrix();
    const Eigen::Vector3d t(U(rng), U(rng), U(rng));
    std::array<Eigen::Vector3d, 3> X, y;
    for (std::size_t i = 0; i < 3; ++i) {
      const Eigen::Vector3d pc(1.5 * U(rng), 1.2 * U(rng), 4.0 + 3.0 * U(rng));
      X[i] = R.transpose() * (pc - t);
      y[i] = pc / pc.z();
    }
    out.emplace_back(X, y);
  }
  return out;
}

void BM_P3p(benchmark::State& st, bool opencv) {
  cv::setNumThreads(1);
  const auto problems = p3p_problems();
  std::size_t i = 0;
  double solutions = 0;
  for (auto _ : st) {
    const auto& [X, y] = problems[i++ % problems.size()];
    if (!opencv) {
      std::array<P3pSolution, 4> out;
      solutions += solve_p3p(X, y, out);
      benchmark::DoNotOptimize(out);
      continue;
    }
    std::vector<cv::Point3d> S;
    std::vector<cv::Point2d> s;
    for (std::size_t k = 0; k < 3; ++k) {
      S.emplace_back(X[k].x(), X[k].y(), X[k].z());
      s.emplace_back(y[k].x(), y[k].y());
    }
    std::vector<cv::Mat> rv, tv;
    const int n = cv::solveP3P(S, s, cv::Matx33d::eye(), cv::noArray(), rv, tv, cv::SOLVEPNP_AP3P);
    for (int k = 0; k < n; ++k) {
      cv::Mat Rm;
      cv::Rodrigues(rv[static_cast<std::size_t>(k)], Rm);
      benchmark::DoNotOptimize(Rm.data);
    }
    solutions += n;
  }
  st.counters["solutions"] = benchmark::Counter(solutions, benchmark::Counter::kAvgIterations);
}

}  // namespace

BENCHMARK_CAPTURE(BM_P3p, lambda_twist, false);
BENCHMARK_CAPTURE(BM_P3p, opencv_ap3p, true);
BENCHMARK(BM_PhotometricAlign)->Args({0, 4000})->Args({1, 4000})->Args({1, 1000})->Args({2, 4000})->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Match, scalar, MatchKernel::scalar)->Arg(1500)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Match, avx512, MatchKernel::avx512)->Arg(1500)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Match, avx2, MatchKernel::avx2)->Arg(1500)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExtractFeatures)->Arg(500)->Arg(800)->Arg(1500)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MatchAndPnP, epnp, PnpMethod::kEpnp)->Arg(500)->Arg(800)->Arg(1500)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MatchAndPnP, lo_ap3p, PnpMethod::kLoAp3p)->Arg(1500)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MatchAndPnP, lo_p3p, PnpMethod::kLoP3p)->Arg(1500)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MatchAndPnP, lo_p3p_no_search_by_projection, PnpMethod::kLoP3p, false)
    ->Arg(1500)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
