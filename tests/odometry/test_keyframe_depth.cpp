#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "popslam/core/error.h"
#include "popslam/core/order_statistics.h"
#include "popslam/io/calibration.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/odometry/keyframe_depth.h"
#include "popslam/synth/synth_sequence.h"
#include "../small_scene.h"

using namespace popslam;

namespace {

using test::grey;

// Median relative depth error |z - z_gt| / z_gt over the pixels with both an
// estimate and a GT depth; n: how many.
double median_relative_error(const cv::Mat& z, const cv::Mat& z_gt, int* n = nullptr) {
  std::vector<double> e;
  for (int y = 0; y < z.rows; ++y)
    for (int x = 0; x < z.cols; ++x) {
      const float a = z.at<float>(y, x), b = z_gt.at<float>(y, x);
      if (a > 0 && b > 0) e.push_back(std::abs(a - b) / b);
    }
  if (n) *n = static_cast<int>(e.size());
  if (e.empty()) return 1e9;
  return upper_median(e);
}

// The median GT depth of kd's semi-dense pixels (the plain start's depth); n: how many.
double median_semi_dense_depth(const KeyframeDepth& kd, const cv::Mat& z_gt, std::size_t& n) {
  std::vector<double> zs;
  for (int y = 0; y < z_gt.rows; ++y)
    for (int x = 0; x < z_gt.cols; ++x)
      if (kd.semi_dense().at<std::uint8_t>(y, x) && z_gt.at<float>(y, x) > 0) zs.push_back(z_gt.at<float>(y, x));
  n = zs.size();
  return zs.empty() ? 0 : upper_median(zs);
}

synth::SynthSequence room(int frames) { return test::small_scene("room", frames); }

// A random texture, blurred so that its gradients are smooth at the sample spacing.
cv::Mat texture(int w, int h, unsigned seed) {
  cv::Mat img(h, w, CV_8U);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(u(rng));
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.5);
  return img;
}

// depth with a relative Gaussian noise of rel_sigma (seeded) and its sigma:
// a stand-in for the pop-up depth.
std::pair<cv::Mat, cv::Mat> noisy_depth(const cv::Mat& depth, double rel_sigma, unsigned seed) {
  cv::Mat noisy = depth.clone(), sigma(depth.size(), CV_32F, cv::Scalar(0));
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, rel_sigma);
  for (int y = 0; y < noisy.rows; ++y)
    for (int x = 0; x < noisy.cols; ++x) {
      float& z = noisy.at<float>(y, x);
      if (z > 0) {
        sigma.at<float>(y, x) = static_cast<float>(rel_sigma * z);
        z = static_cast<float>(z * (1 + noise(rng)));
      }
    }
  return {noisy, sigma};
}

// The estimates whose relative sigma fell below 0.3 (stereo measured them;
// the constant start has 0.5).
cv::Mat measured_depth(const KeyframeDepth& kd) {
  cv::Mat z = kd.depth(), sigma = kd.depth_sigma();
  for (int y = 0; y < z.rows; ++y)
    for (int x = 0; x < z.cols; ++x)
      if (!(sigma.at<float>(y, x) < 0.3f * z.at<float>(y, x))) z.at<float>(y, x) = 0;
  return z;
}

}  // namespace

// The paper's rules: (1) a pixel without depth, or whose relative sigma is
// above the threshold, takes the pop-up depth and its variance; (2) otherwise
// both fuse as a product of Gaussians in inverse depth (exact arithmetic).
TEST(KeyframeDepth, PopupDepthReplacesOrFusesByThePapersRules) {
  const Camera cam(200, 200, 80, 60, 160, 120);
  const cv::Mat img = texture(160, 120, 1);
  KeyframeDepthOptions opt;
  KeyframeDepth kd(cam, img, opt);
  ASSERT_GT(cv::countNonZero(kd.semi_dense()), 1000);
  const cv::Mat z1(120, 160, CV_32F, cv::Scalar(2.0f)), s1(120, 160, CV_32F, cv::Scalar(0.2f));
  const DepthUpdateStats a = kd.fuse_depth(z1, s1);
  EXPECT_EQ(a.replaced, cv::countNonZero(kd.semi_dense()));  // rule (1): no depth yet
  EXPECT_EQ(a.fused, 0);
  int x = -1, y = -1;
  for (int v = 0; v < 120 && x < 0; ++v)
    for (int u = 0; u < 160; ++u)
      if (kd.semi_dense().at<std::uint8_t>(v, u)) {
        x = u, y = v;
        break;
      }
  // sigma_d = sigma_z / z^2 = 0.05, d = 0.5: relative 0.1 < 0.2, so rule (2) next.
  EXPECT_NEAR(kd.inverse_depth().at<float>(y, x), 0.5, 1e-7);
  EXPECT_NEAR(kd.variance().at<float>(y, x), 0.05 * 0.05, 1e-9);
  const cv::Mat z2(120, 160, CV_32F, cv::Scalar(2.5f)), s2(120, 160, CV_32F, cv::Scalar(0.5f));
  const DepthUpdateStats b = kd.fuse_depth(z2, s2);
  EXPECT_EQ(b.fused, a.replaced);
  const double d2 = 0.4, v2 = std::pow(0.5 / 6.25, 2), v1 = 0.05 * 0.05;
  EXPECT_NEAR(kd.inverse_depth().at<float>(y, x), (v2 * 0.5 + v1 * d2) / (v1 + v2), 1e-6);
  EXPECT_NEAR(kd.variance().at<float>(y, x), v1 * v2 / (v1 + v2), 1e-8);
  // A constant start with sigma 50 %: rule (1) replaces it outright.
  kd.set_constant(4.0, 0.5);
  const DepthUpdateStats c = kd.fuse_depth(z1, s1);
  EXPECT_EQ(c.replaced, a.replaced);
  EXPECT_NEAR(kd.depth().at<float>(y, x), 2.0, 1e-6);
  EXPECT_NEAR(kd.depth_sigma().at<float>(y, x), 0.2, 1e-6);
}

// Propagating a fronto-parallel plane: every moved pixel lands on the plane's
// new depth, its variance scaled by (d'/d)^4 plus the prediction noise.
TEST(KeyframeDepth, PropagationOfAPlaneKeepsItsDepth) {
  const Camera cam(200, 200, 80, 60, 160, 120);
  const cv::Mat img = texture(160, 120, 2);
  KeyframeDepthOptions opt;
  KeyframeDepth kd(cam, img, opt);
  kd.set_constant(2.0, 0.05);
  // The camera backs off by 0.5 m: the plane is at 2.5 m.
  const SE3 T_new_key(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0.5));
  const KeyframeDepth moved = kd.propagate(T_new_key, img);
  const cv::Mat z = moved.depth();
  int n = 0;
  const double ratio = 0.4 / 0.5, var = std::pow(ratio, 4) * std::pow(0.05 * 0.5, 2) + std::pow(0.01 * 0.4, 2);
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x)
      if (z.at<float>(y, x) > 0) {
        ++n;
        EXPECT_NEAR(z.at<float>(y, x), 2.5, 1e-5);
        EXPECT_NEAR(moved.variance().at<float>(y, x), var, 1e-9);
      }
  // Backing off shrinks the image of the plane to 0.8 of its size: at least
  // half of the new keyframe's semi-dense pixels inside it get a depth.
  EXPECT_GT(n, cv::countNonZero(moved.semi_dense()) / 2 * 0.8 * 0.8) << n;
}

TEST(KeyframeDepth, BadInputIsRefused) {
  const Camera cam(200, 200, 80, 60, 160, 120);
  KeyframeDepthOptions opt;
  EXPECT_THROW(KeyframeDepth(cam, cv::Mat(120, 160, CV_8UC3), opt), Error);
  EXPECT_THROW(KeyframeDepth(cam, cv::Mat(100, 160, CV_8U), opt), Error);
  KeyframeDepth kd(cam, texture(160, 120, 3), opt);
  EXPECT_THROW(kd.update(cv::Mat(120, 160, CV_8UC3), SE3()), Error);
  EXPECT_THROW(kd.fuse_depth(cv::Mat(120, 160, CV_64F), cv::Mat()), Error);
  EXPECT_THROW(kd.set_constant(0, 0.1), Error);
  opt.max_inverse_depth = opt.min_inverse_depth;
  EXPECT_THROW(KeyframeDepth(cam, texture(160, 120, 3), opt), Error);
  // No motion: no parallax, no estimate, no NaN.
  KeyframeDepth still(cam, texture(160, 120, 4), KeyframeDepthOptions{});
  const DepthUpdateStats st = still.update(texture(160, 120, 4), SE3());
  EXPECT_EQ(st.fused + st.replaced, 0);
  EXPECT_EQ(still.estimates(), 0);
}

// Small-baseline stereo on rendered frames of the synthetic room at the GT
// relative poses: from a constant start (the plain direct start) and from
// the GT depth with 20 % noise (a stand-in for the pop-up's).
TEST(KeyframeDepth, StereoOnRenderedFramesRefinesTheDepth) {
  const synth::SynthSequence seq = room(12);
  const synth::SynthFrame& key = seq.frames[0];
  KeyframeDepth plain(seq.camera, grey(key.rgb), KeyframeDepthOptions{});
  // The constant start: the median GT depth of the semi-dense pixels, sigma 50 %.
  std::size_t n_gt = 0;
  const double z_median = median_semi_dense_depth(plain, key.depth, n_gt);
  ASSERT_GT(n_gt, 500u);
  plain.set_constant(z_median, 0.5);
  const double plain0 = median_relative_error(plain.depth(), key.depth);
  for (std::size_t i = 1; i < seq.frames.size(); ++i) {
    const SE3 T_cur_key = seq.frames[i].T_world_cam.inverse() * key.T_world_cam;
    const DepthUpdateStats st = plain.update(grey(seq.frames[i].rgb), T_cur_key);
    EXPECT_EQ(st.candidates, static_cast<int>(cv::countNonZero(plain.semi_dense())));
    EXPECT_GT(st.fused, 0) << "frame " << i;
  }
  const double plain1 = median_relative_error(plain.depth(), key.depth);
  int m = 0;
  const double stereo = median_relative_error(measured_depth(plain), key.depth, &m);
  // Measured here: 568 of 1736 semi-dense pixels, median 2.4 %. Bound: at
  // frame 11 (0.36 m of baseline at 2-3 m, 30-45 px of disparity) half a
  // pixel of match error is 1-2 % of depth; 5 % allows the renderer's
  // aliased edges. The count: a quarter of the semi-dense pixels (the others
  // have gradients along their epipolar lines or no unambiguous match).
  EXPECT_LT(stereo, 0.05) << m << " px";
  EXPECT_GT(m, static_cast<int>(n_gt) / 4);
  EXPECT_LT(plain1, plain0);

  // Depth-Enhanced: the same frames from the GT depth with 10 % noise and
  // its sigma (the pop-up's role), fused by rule (1), then the same stereo.
  KeyframeDepth enhanced(seq.camera, grey(key.rgb), KeyframeDepthOptions{});
  const auto [noisy, noisy_sigma] = noisy_depth(key.depth, 0.1, 7);
  enhanced.fuse_depth(noisy, noisy_sigma);
  const double enhanced0 = median_relative_error(enhanced.depth(), key.depth);
  for (std::size_t i = 1; i < seq.frames.size(); ++i)
    enhanced.update(grey(seq.frames[i].rgb), seq.frames[i].T_world_cam.inverse() * key.T_world_cam);
  const double enhanced1 = median_relative_error(enhanced.depth(), key.depth);
  std::printf("median depth error: plain %.4f -> %.4f (stereo-measured %.4f on %d px), enhanced %.4f -> %.4f\n", plain0,
              plain1, stereo, m, enhanced0, enhanced1);
  // Stereo refines the pixels it measures (half-normal median of 10 %: 6.7 %).
  EXPECT_LT(enhanced1, enhanced0) << enhanced0;
  // The paper's claim (and issue 30's target): the fused depth at least 2x
  // better than the plain direct start's over the same frames.
  EXPECT_LT(2 * enhanced1, plain1) << "enhanced " << enhanced1 << ", plain " << plain1;
}

// Real images: ICL-NUIM office kt3 (a test set: reported, nothing tuned on
// it), keyframe 0 refined by frames 10-90 at their GT relative poses,
// against the GT depth; the same two starts as above.
TEST(KeyframeDepth, StereoOnIclFramesRefinesTheDepth) {
  const std::string dir = std::string(POPSLAM_SHARED_DIR) + "/data/icl_office_kt3";
  Camera cam = load_camera("icl");
  Sequence seq = read_sequence(dir);
  to_standard_convention(cam, seq);
  ASSERT_GT(seq.frames.size(), 90u);
  const SequenceFrame& key = seq.frames[0];
  ASSERT_TRUE(key.T_world_cam_gt);
  const cv::Mat key_gray = load_gray(key.rgb_path), key_depth = load_depth(key.depth_path, seq.depth_scale);
  KeyframeDepth plain(cam, key_gray, KeyframeDepthOptions{}), enhanced(cam, key_gray, KeyframeDepthOptions{});
  std::size_t n_gt = 0;
  const double z_median = median_semi_dense_depth(plain, key_depth, n_gt);
  ASSERT_GT(n_gt, 1000u);
  plain.set_constant(z_median, 0.5);
  const auto [noisy, noisy_sigma] = noisy_depth(key_depth, 0.1, 11);
  enhanced.fuse_depth(noisy, noisy_sigma);
  const double plain0 = median_relative_error(plain.depth(), key_depth);
  const double enhanced0 = median_relative_error(enhanced.depth(), key_depth);
  for (std::size_t i = 10; i <= 90; i += 10) {
    const SequenceFrame& f = seq.frames[i];
    ASSERT_TRUE(f.T_world_cam_gt);
    const SE3 T_cur_key = f.T_world_cam_gt->inverse() * *key.T_world_cam_gt;
    const cv::Mat g = load_gray(f.rgb_path);
    plain.update(g, T_cur_key);
    enhanced.update(g, T_cur_key);
    const double p = median_relative_error(plain.depth(), key_depth), e = median_relative_error(enhanced.depth(), key_depth);
    std::printf("ICL frame %zu: plain %.4f enhanced %.4f\n", i, p, e);
    // The paper's claim: the pop-up's start stays ahead of the plain one at
    // every step (issue 30's 2x over the first second: measured 2.6x at
    // frame 10, 2.1x at 20, 1.5x at 30 with this 10 % stand-in).
    EXPECT_LT(e, p) << "frame " << i;
  }
  int m = 0;
  const double stereo = median_relative_error(measured_depth(plain), key_depth, &m);
  const double plain1 = median_relative_error(plain.depth(), key_depth);
  const double enhanced1 = median_relative_error(enhanced.depth(), key_depth);
  std::printf("ICL median depth error: plain %.4f -> %.4f (stereo-measured %.4f on %d of %zu px), enhanced %.4f -> %.4f\n",
              plain0, plain1, stereo, m, n_gt, enhanced0, enhanced1);
  EXPECT_LT(plain1, plain0);
  EXPECT_LT(enhanced1, enhanced0);
}
