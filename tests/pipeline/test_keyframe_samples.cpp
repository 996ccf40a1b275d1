// The compact dense samples (pipeline/keyframe_samples.h) give exactly the
// samples a direct scan of the pop-up labels gives: every step-th pixel of a
// kept plane, its landmark and its colour, in row-major order.
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/core.hpp>
#include <vector>

#include "popslam/pipeline/keyframe_samples.h"
#include "popslam/pipeline/keyframe_support.h"

using namespace popslam;

namespace {

// The scan the samples used to be stored from: every step-th pixel (from
// step / 2) of index whose plane maps to a landmark, colour from bgr
// (clamped to its size).
std::vector<PixelSample> scan(const cv::Mat& index, const std::vector<int>& landmark_of, const cv::Mat& bgr, int step) {
  std::vector<PixelSample> out;
  for (int v = step / 2; v < index.rows; v += step)
    for (int u = step / 2; u < index.cols; u += step) {
      const int i = index.at<short>(v, u);
      if (i < 0 || i >= static_cast<int>(landmark_of.size()) || landmark_of[static_cast<std::size_t>(i)] < 0) continue;
      const cv::Vec3b c = bgr.at<cv::Vec3b>(std::min(v, bgr.rows - 1), std::min(u, bgr.cols - 1));
      out.push_back({static_cast<std::uint16_t>(u), static_cast<std::uint16_t>(v), landmark_of[static_cast<std::size_t>(i)],
                     c[0], c[1], c[2]});
    }
  return out;
}

// Plane labels in blocks and stripes of random widths (runs start and end
// on and off the sampled columns), some planes not kept (-1), random colours.
struct Labels {
  cv::Mat index, bgr;
  std::vector<int> landmark_of{7, -1, 3, 12, -1};
};

Labels labels(int rows, int cols, unsigned seed) {
  Labels l;
  cv::RNG rng(seed);
  l.index.create(rows, cols, CV_16S);
  for (int v = 0; v < rows; ++v) {
    int u = 0;
    while (u < cols) {
      const int len = 1 + rng.uniform(0, 13);
      const auto pi = static_cast<short>(rng.uniform(-1, 6));  // 5 is past landmark_of: no landmark
      for (int e = u; e < std::min(cols, u + len); ++e) l.index.at<short>(v, e) = pi;
      u += len;
    }
  }
  l.bgr.create(rows, cols, CV_8UC3);
  rng.fill(l.bgr, cv::RNG::UNIFORM, 0, 256);
  return l;
}

void expect_same(const std::vector<PixelSample>& a, const std::vector<PixelSample>& b, bool colour) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].u, b[i].u) << i;
    EXPECT_EQ(a[i].v, b[i].v) << i;
    EXPECT_EQ(a[i].landmark, b[i].landmark) << i;
    if (colour) {
      EXPECT_EQ(a[i].b, b[i].b) << i;
      EXPECT_EQ(a[i].g, b[i].g) << i;
      EXPECT_EQ(a[i].r, b[i].r) << i;
    }
  }
}

}  // namespace

TEST(KeyframeSamples, SameSamplesAsAScanOfTheLabelsAtEveryStep) {
  for (int step : {1, 2, 3, 4, 7}) {
    const Labels l = labels(61, 83, 100u + static_cast<unsigned>(step));
    const KeyframeSupport s = encode_support(l.index, l.landmark_of);
    const std::vector<PixelSample> want = scan(l.index, l.landmark_of, l.bgr, step);
    ASSERT_FALSE(want.empty());
    SCOPED_TRACE(step);
    expect_same(expand_samples(s, sample_support(s, l.bgr, step, true)), want, true);
    // Without colours: the same pixels and landmarks, and 3 bytes a sample
    // fewer kept.
    const KeyframeSamples bare = sample_support(s, l.bgr, step, false);
    EXPECT_TRUE(bare.bgr.empty());
    expect_same(expand_samples(s, bare), want, false);
  }
}

TEST(KeyframeSamples, ColourFromTheNearestPixelOfASmallerImage) {
  const Labels l = labels(40, 50, 7u);
  const cv::Mat small = l.bgr(cv::Rect(0, 0, 30, 25)).clone();
  const KeyframeSupport s = encode_support(l.index, l.landmark_of);
  expect_same(expand_samples(s, sample_support(s, small, 4, true)), scan(l.index, l.landmark_of, small, 4), true);
}

TEST(KeyframeSamples, NoSamplesWithoutAnImage) {
  const Labels l = labels(20, 20, 3u);
  const KeyframeSupport s = encode_support(l.index, l.landmark_of);
  ASSERT_FALSE(s.runs.empty());
  EXPECT_TRUE(expand_samples(s, sample_support(s, cv::Mat(), 4, true)).empty());
}
