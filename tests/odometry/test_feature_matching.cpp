// Descriptor matching (odometry/feature_matching.h): every kernel against the
// definition written out as an all-pairs search, on real TUM fr3/cabinet
// keyframe pairs and on generated descriptors full of ties.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "popslam/core/error.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/odometry/feature_matching.h"

namespace popslam {
namespace {

const std::string kCabinet = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";

// The definition of match_features written out as an all-pairs search: for
// each prev keypoint the best and second-best Hamming distance over the cur
// keypoints within the radius (first best kept on ties), the ratio test, and
// mutual best (the smaller prev index wins a cur keypoint on ties).
// centres (optional): search around these instead of a's keypoints; a
// non-finite centre is not searched.
std::vector<cv::DMatch> all_pairs_match(const FeatureFrame& a, const FeatureFrame& b, const FeatureOdometryOptions& o,
                                        const std::vector<cv::Point2f>* centres = nullptr, bool mutual = true) {
  const int na = a.descriptors.rows, nb = b.descriptors.rows;
  constexpr int kNone = 1 << 30;
  std::vector<int> best(na, kNone), second(na, kNone), best_j(na, -1), back(nb, kNone), back_i(nb, -1);
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < nb; ++j) {
      const cv::Point2f c = centres ? (*centres)[i] : a.points[i];
      if (!std::isfinite(c.x) || !std::isfinite(c.y)) continue;
      const cv::Point2f d = c - b.points[j];
      if (o.search_radius_px > 0 && d.x * d.x + d.y * d.y > o.search_radius_px * o.search_radius_px) continue;
      const int h = static_cast<int>(cv::norm(a.descriptors.row(i), b.descriptors.row(j), cv::NORM_HAMMING));
      if (h < best[i]) {
        second[i] = best[i];
        best[i] = h;
        best_j[i] = j;
      } else if (h < second[i]) {
        second[i] = h;
      }
      if (h < back[j]) {
        back[j] = h;
        back_i[j] = i;
      }
    }
  // Not mutual: a cur keypoint goes to the ratio-passing prev feature
  // nearest it in descriptor (the smaller index on ties).
  std::vector<int> owner(nb, -1);
  for (int i = 0; i < na; ++i) {
    const int j = best_j[i];
    if (j < 0 || best[i] > o.max_hamming || (second[i] < kNone && best[i] > o.ratio * second[i])) continue;
    if (mutual ? back_i[j] == i : (owner[j] < 0 || best[i] < best[owner[j]])) owner[j] = i;
  }
  std::vector<cv::DMatch> out;
  for (int i = 0; i < na; ++i)
    if (best_j[i] >= 0 && owner[best_j[i]] == i) out.emplace_back(i, best_j[i], static_cast<float>(best[i]));
  return out;
}

void expect_same(const std::vector<cv::DMatch>& got, const std::vector<cv::DMatch>& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].queryIdx, want[i].queryIdx) << what << " match " << i;
    EXPECT_EQ(got[i].trainIdx, want[i].trainIdx) << what << " match " << i;
    EXPECT_EQ(got[i].distance, want[i].distance) << what << " match " << i;
  }
}

class FeatureMatching : public ::testing::TestWithParam<MatchKernel> {
 protected:
  void SetUp() override {
    if (!match_kernel_available(GetParam())) GTEST_SKIP() << "this CPU cannot run the kernel";
  }
};

// The grid search is an acceleration only: on real cabinet pairs it returns
// exactly the all-pairs matches, with and without a radius. The visiting
// order cannot matter: ties between prev keypoints resolve to the smaller
// index in both, and a tie for a prev keypoint's best distance fails the
// ratio test whichever cur keypoint is kept.
TEST_P(FeatureMatching, EqualsAllPairsOnCabinet) {
  const Sequence seq = read_sequence(kCabinet);
  FeatureOdometryOptions opt;
  int compared = 0;
  for (std::size_t k = 0; k + 1 < seq.frames.size(); k += 12) {
    const FeatureFrame fa = extract_features(load_rgb(seq.frames[k].rgb_path), opt);
    const FeatureFrame fb = extract_features(load_rgb(seq.frames[k + 1].rgb_path), opt);
    // 0.1 px: cells of 0.05 px, more than the grid holds (clamped at its border).
    for (const double radius : {160.0, 40.0, 0.1, 0.0}) {
      FeatureOdometryOptions o = opt;
      o.search_radius_px = radius;
      const std::vector<cv::DMatch> want = all_pairs_match(fa, fb, o);
      expect_same(match_features(fa, fb, o, GetParam()), want,
                  "pair " + std::to_string(k) + " radius " + std::to_string(radius));
      compared += static_cast<int>(want.size());
    }
  }
  EXPECT_GT(compared, 100);  // the pairs have ~80 matches each at 160 px
}

// Generated frames: keypoints on a coarse lattice (many exactly at the
// radius), descriptors from four patterns plus one flipped bit (many equal
// distances), counts that are not multiples of the eight lanes, and 16-byte
// descriptors (two words, the kernels' general path).
FeatureFrame generated(int n, int bytes, std::mt19937& rng) {
  FeatureFrame f;
  std::uniform_int_distribution<int> cell(0, 20), pattern(0, 3), bit(0, 8 * bytes - 1);
  cv::Mat base(4, bytes, CV_8U);
  cv::RNG(5).fill(base, cv::RNG::UNIFORM, 0, 256);
  f.descriptors.create(n, bytes, CV_8U);
  for (int i = 0; i < n; ++i) {
    f.points.emplace_back(static_cast<float>(10 * cell(rng)), static_cast<float>(10 * cell(rng)));
    base.row(pattern(rng)).copyTo(f.descriptors.row(i));
    const int b = bit(rng);
    f.descriptors.at<uchar>(i, b / 8) ^= static_cast<uchar>(1u << (b % 8));
  }
  f.plane.assign(static_cast<std::size_t>(n), -1);
  return f;
}

TEST_P(FeatureMatching, EqualsAllPairsWithTies) {
  std::mt19937 rng(3);
  int compared = 0;
  for (const int bytes : {32, 16})
    for (const int n : {1, 7, 9, 100, 301}) {
      const FeatureFrame a = generated(n, bytes, rng), b = generated(n + 3, bytes, rng);
      for (const double radius : {30.0, 10.0, 0.0}) {
        FeatureOdometryOptions o;
        o.search_radius_px = radius;
        const std::vector<cv::DMatch> want = all_pairs_match(a, b, o);
        expect_same(match_features(a, b, o, GetParam()), want,
                    std::to_string(bytes) + " bytes, n " + std::to_string(n) + ", radius " + std::to_string(radius));
        compared += static_cast<int>(want.size());
      }
    }
  EXPECT_GT(compared, 100);
}

// Search by projection: each prev feature searched around a given centre
// (here its position moved by (25, -10) px, every third one not searched)
// gives the all-pairs definition around those centres.
TEST_P(FeatureMatching, SearchCentresEqualAllPairsAroundThem) {
  const Sequence seq = read_sequence(kCabinet);
  FeatureOdometryOptions opt;
  const FeatureFrame fa = extract_features(load_rgb(seq.frames[10].rgb_path), opt);
  const FeatureFrame fb = extract_features(load_rgb(seq.frames[11].rgb_path), opt);
  std::vector<cv::Point2f> at;
  for (std::size_t i = 0; i < fa.points.size(); ++i)
    at.push_back(i % 3 == 2 ? cv::Point2f(std::numeric_limits<float>::quiet_NaN(), 0.f)
                            : fa.points[i] + cv::Point2f(25.f, -10.f));
  int compared = 0;
  int extra = 0;  // matches that only the non-mutual rule keeps
  for (const double radius : {6.0, 40.0}) {
    FeatureOdometryOptions o = opt;
    o.search_radius_px = radius;
    o.ratio = 0.9;
    for (const bool mutual : {true, false}) {
      const std::vector<cv::DMatch> want = all_pairs_match(fa, fb, o, &at, mutual);
      expect_same(match_features_at(fa, at, fb, radius, o.max_hamming, o.ratio, mutual, GetParam()), want,
                  "radius " + std::to_string(radius) + (mutual ? " mutual" : " not mutual"));
      for (const cv::DMatch& m : want) EXPECT_NE(m.queryIdx % 3, 2);
      compared += static_cast<int>(want.size());
      extra += mutual ? -static_cast<int>(want.size()) : static_cast<int>(want.size());
    }
  }
  EXPECT_GT(compared, 20);
  EXPECT_GE(extra, 0);
  // With the keypoints' own positions it is match_features.
  std::vector<cv::Point2f> own;
  for (const cv::Point2f& k : fa.points) own.push_back(k);
  expect_same(match_features_at(fa, own, fb, opt.search_radius_px, opt.max_hamming, opt.ratio, true, GetParam()),
              match_features(fa, fb, opt, GetParam()), "own positions");
  at.pop_back();
  EXPECT_THROW(match_features_at(fa, at, fb, 6.0, 64, 0.9, true, GetParam()), Error);
}

// The vector kernels against the scalar one on all 57 consecutive cabinet pairs.
void expect_kernel_equals_scalar_on_cabinet(MatchKernel kernel) {
  const Sequence seq = read_sequence(kCabinet);
  FeatureOdometryOptions opt;
  FeatureFrame prev = extract_features(load_rgb(seq.frames[0].rgb_path), opt);
  int matches = 0;
  for (std::size_t k = 1; k < seq.frames.size(); ++k) {
    FeatureFrame cur = extract_features(load_rgb(seq.frames[k].rgb_path), opt);
    const std::vector<cv::DMatch> want = match_features(prev, cur, opt, MatchKernel::scalar);
    expect_same(match_features(prev, cur, opt, kernel), want, "pair " + std::to_string(k));
    matches += static_cast<int>(want.size());
    prev = std::move(cur);
  }
  EXPECT_GT(matches, 57 * 20);
}

TEST(FeatureMatchingKernels, Avx512EqualsScalarOnEveryCabinetPair) {
  if (!match_kernel_available(MatchKernel::avx512)) GTEST_SKIP() << "this CPU has no AVX-512 VPOPCNTDQ";
  expect_kernel_equals_scalar_on_cabinet(MatchKernel::avx512);
}

TEST(FeatureMatchingKernels, Avx2EqualsScalarOnEveryCabinetPair) {
  if (!match_kernel_available(MatchKernel::avx2)) GTEST_SKIP() << "this CPU has no AVX2";
  expect_kernel_equals_scalar_on_cabinet(MatchKernel::avx2);
}

TEST(FeatureMatchingKernels, AutomaticNamesTheKernelItRuns) {
  const char* want = match_kernel_available(MatchKernel::avx512) ? "avx512"
                     : match_kernel_available(MatchKernel::avx2) ? "avx2"
                                                                 : "scalar";
  EXPECT_STREQ(automatic_match_kernel(), want);
  EXPECT_TRUE(match_kernel_available(MatchKernel::scalar));
  EXPECT_TRUE(match_kernel_available(MatchKernel::automatic));
}

INSTANTIATE_TEST_SUITE_P(Kernels, FeatureMatching,
                         ::testing::Values(MatchKernel::automatic, MatchKernel::scalar, MatchKernel::avx512,
                                           MatchKernel::avx2),
                         [](const ::testing::TestParamInfo<MatchKernel>& i) {
                           return std::string(i.param == MatchKernel::automatic ? "automatic"
                                              : i.param == MatchKernel::scalar  ? "scalar"
                                              : i.param == MatchKernel::avx512  ? "avx512"
                                                                                : "avx2");
                         });

}  // namespace
}  // namespace popslam
