// Place recognition (place/): loading the shipped vocabulary, the
// bag-of-words transform of one keyframe's ORB descriptors, and keyframe
// database queries as the database grows. One core.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>

#include "popslam/odometry/feature_odometry.h"
#include "popslam/place/keyframe_database.h"
#include "popslam/place/vocabulary.h"
#include "popslam/segment/shipped_model.h"

using namespace popslam;

namespace {

const std::string& vocabulary_file() {
  static const std::string f = find_shipped_model(kShippedVocabularyFile);
  return f;
}

const Vocabulary& vocabulary() {
  static const Vocabulary v = Vocabulary::load(vocabulary_file());
  return v;
}

// ORB descriptors (up to 1000, the odometry's extractor) of every 5th ICSL
// corridor frame.
const std::vector<cv::Mat>& keyframe_descriptors() {
  static const std::vector<cv::Mat> d = [] {
    cv::setNumThreads(1);
    FeatureOdometryOptions o;
    o.max_features = 1000;
    std::vector<cv::Mat> out;
    for (int i = 81; i <= 230; i += 5) {
      char name[64];
      std::snprintf(name, sizeof name, "/data/icsl_corridor_train/rgb/%010d.png", i);
      out.push_back(extract_features(cv::imread(POPSLAM_SHARED_DIR + std::string(name)), o).descriptors);
    }
    return out;
  }();
  return d;
}

// n keyframes like real ones: a real frame's descriptors with 5 % of the
// bits flipped and a random 70 % of the rows, so that no two are the same.
std::vector<BowVector> keyframe_vectors(int n) {
  std::mt19937 rng(1);
  std::bernoulli_distribution flip(0.05), keep(0.7);
  std::vector<BowVector> out;
  const auto& frames = keyframe_descriptors();
  for (int k = 0; k < n; ++k) {
    const cv::Mat& src = frames[static_cast<std::size_t>(k) % frames.size()];
    cv::Mat d;
    for (int r = 0; r < src.rows; ++r)
      if (keep(rng)) d.push_back(src.row(r));
    for (int r = 0; r < d.rows; ++r)
      for (int b = 0; b < 256; ++b)
        if (flip(rng)) d.at<uchar>(r, b / 8) ^= static_cast<uchar>(1u << (b % 8));
    out.push_back(vocabulary().transform(d));
  }
  return out;
}

void BM_VocabularyLoad(benchmark::State& st) {
  std::size_t words = 0;
  for (auto _ : st) words = Vocabulary::load(vocabulary_file()).word_count();
  st.counters["words"] = static_cast<double>(words);
}
BENCHMARK(BM_VocabularyLoad)->Unit(benchmark::kMillisecond);

void BM_Transform(benchmark::State& st) {
  const auto& frames = keyframe_descriptors();
  std::size_t i = 0, descriptors = 0;
  for (auto _ : st) {
    const cv::Mat& d = frames[i++ % frames.size()];
    benchmark::DoNotOptimize(vocabulary().transform(d));
    descriptors += static_cast<std::size_t>(d.rows);
  }
  st.counters["descriptors"] = benchmark::Counter(static_cast<double>(descriptors), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_Transform)->Unit(benchmark::kMicrosecond);

void BM_Query(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const std::vector<BowVector> v = keyframe_vectors(n + 64);
  KeyframeDatabase db;
  for (int k = 0; k < n; ++k) db.add(k, v[static_cast<std::size_t>(k)]);
  std::size_t i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(db.query(v[static_cast<std::size_t>(n) + i++ % 64], n));
  st.counters["keyframes"] = n;
}
BENCHMARK(BM_Query)->Arg(500)->Arg(2000)->Arg(10000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
