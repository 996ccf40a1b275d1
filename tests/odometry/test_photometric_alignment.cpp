// Direct alignment (odometry/photometric_alignment.h) on an image pair made
// from a textured plane with a known motion: the current image is the
// reference warped by the plane's homography, with a brightness change.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <opencv2/imgproc.hpp>
#include <algorithm>
#include <cstdio>
#include <random>
#include <vector>

#include "popslam/core/error.h"
#include "popslam/io/calibration.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/odometry/photometric_alignment.h"

namespace popslam {
namespace {

const Camera kCam(525, 525, 319.5, 239.5, 640, 480);

// Smoothed random texture (blobs of ~10 px), 8-bit.
cv::Mat texture(unsigned seed) {
  cv::Mat noise(480, 640, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 3.0);
  cv::normalize(noise, noise, 30, 220, cv::NORM_MINMAX);
  cv::Mat out;
  noise.convertTo(out, CV_8U);
  return out;
}

struct Pair {
  cv::Mat ref, cur, depth;
  SE3 T_cur_ref;
};

// Plane z = 2 in the reference camera; cur = T_cur_ref; brightness
// I_cur = gain I_ref + offset.
Pair make_pair(const SE3& T, double gain, double offset) {
  Pair p;
  p.T_cur_ref = T;
  p.ref = texture(7);
  p.depth = cv::Mat(480, 640, CV_32F, cv::Scalar(2.0f));
  // x_cur ~ K (R + t n^T / d) K^-1 x_ref for the plane n^T X = d (n = e_z, d = 2).
  const Eigen::Matrix3d K = (Eigen::Matrix3d() << kCam.fx(), 0, kCam.cx(), 0, kCam.fy(), kCam.cy(), 0, 0, 1).finished();
  const Eigen::Matrix3d H = K * (T.rotation() + T.translation() * Eigen::Vector3d::UnitZ().transpose() / 2.0) * K.inverse();
  cv::Matx33d Hm;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Hm(r, c) = H(r, c);
  cv::Mat warped;
  cv::warpPerspective(p.ref, warped, cv::Mat(Hm), p.ref.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  warped.convertTo(p.cur, CV_8U, gain, offset);
  return p;
}

TEST(PhotometricAlignment, RecoversAPlaneMotionWithABrightnessChange) {
  // 4 cm sideways, 1 cm down, 3 cm forward, 2 deg about the optical axis:
  // ~15 px of motion at 2 m. (A yaw with a sideways translation is nearly
  // ambiguous on one fronto-parallel plane: measured to converge 0.17 m off.)
  const SE3 T(Eigen::Quaterniond(Eigen::AngleAxisd(2 * M_PI / 180, Eigen::Vector3d::UnitZ())),
              Eigen::Vector3d(0.04, 0.01, -0.03));
  const Pair p = make_pair(T, 1.1, 5.0);
  const PhotometricAlignmentResult r = align_photometric(kCam, p.ref, p.depth, p.cur, SE3(), {});
  ASSERT_TRUE(r.ok) << r.points << " " << r.inlier_fraction << " " << r.rms << " " << (T.inverse() * r.T_cur_ref).log().transpose();
  const Eigen::Matrix<double, 6, 1> e = (T.inverse() * r.T_cur_ref).log();
  // Exact data up to the 8-bit rounding and the interpolation of the warp:
  // sub-millimetre, hundredths of a degree.
  EXPECT_LT(e.head<3>().norm(), 0.002);
  EXPECT_LT(e.tail<3>().norm() * 180 / M_PI, 0.05);
  // The brightness prior keeps the gain near 1 and lets the offset take the
  // change: at mid grey the model still predicts the true brightness.
  EXPECT_NEAR(r.gain * 125 + r.offset, 1.1 * 125 + 5, 2.0);
  EXPECT_GT(r.inlier_fraction, 0.9);
  // The same stopping at half resolution, a little less exact.
  PhotometricAlignmentOptions half;
  half.finest_level = 1;
  const PhotometricAlignmentResult h = align_photometric(kCam, p.ref, p.depth, p.cur, SE3(), half);
  ASSERT_TRUE(h.ok) << h.points << " " << h.inlier_fraction << " " << h.rms << " " << (T.inverse() * h.T_cur_ref).log().transpose();
  EXPECT_LT((T.inverse() * h.T_cur_ref).log().head<3>().norm(), 0.005);
}

// The information matrix predicts the estimate's spread: the same pair with
// independent image noise of 6 grey levels, 16 seeds; the per-axis standard
// deviations of the left error log(T_est T_true^-1) against those of the
// inverse information.
TEST(PhotometricAlignment, InformationPredictsTheSpreadUnderNoise) {
  const SE3 T(Eigen::Quaterniond(Eigen::AngleAxisd(1 * M_PI / 180, Eigen::Vector3d::UnitY())),
              Eigen::Vector3d(0.03, 0.0, -0.02));
  const Pair p = make_pair(T, 1.0, 0.0);
  constexpr int kSeeds = 16;
  std::vector<Eigen::Matrix<double, 6, 1>> errs;
  Eigen::Matrix<double, 6, 6> info_mean = Eigen::Matrix<double, 6, 6>::Zero();
  for (int s = 0; s < kSeeds; ++s) {
    cv::Mat noise(p.cur.size(), CV_32F), cur;
    cv::RNG rng(100 + s);
    rng.fill(noise, cv::RNG::NORMAL, 0, 6.0);
    cv::Mat curf;
    p.cur.convertTo(curf, CV_32F);
    curf += noise;
    curf.convertTo(cur, CV_8U);
    const PhotometricAlignmentResult r = align_photometric(kCam, p.ref, p.depth, cur, SE3(), {});
    ASSERT_TRUE(r.ok) << s;
    // Symmetric and positive definite.
    EXPECT_LT((r.information - r.information.transpose()).norm(), 1e-9 * r.information.norm());
    EXPECT_GT(r.information.selfadjointView<Eigen::Lower>().eigenvalues().minCoeff(), 0.0);
    errs.push_back((r.T_cur_ref * T.inverse()).log());
    info_mean += r.information / kSeeds;
  }
  Eigen::Matrix<double, 6, 1> mean = Eigen::Matrix<double, 6, 1>::Zero();
  for (const auto& e : errs) mean += e / kSeeds;
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();
  for (const auto& e : errs) cov += (e - mean) * (e - mean).transpose() / (kSeeds - 1);
  const Eigen::Matrix<double, 6, 6> predicted = info_mean.inverse();
  // Measured: empirical / predicted std 1.34-1.47 on all six axes (the model
  // ignores the bilinear interpolation's correlation and the 8-bit rounding
  // of the noise). Bound: 16 seeds give a sample std within +-36 % at two
  // standard errors (1 / sqrt(2 * 15) each); a factor 2 either way.
  for (int i = 0; i < 6; ++i) {
    const double ratio = std::sqrt(cov(i, i) / predicted(i, i));
    EXPECT_GT(ratio, 0.5) << "axis " << i;
    EXPECT_LT(ratio, 2.0) << "axis " << i;
  }
}

TEST(PhotometricAlignment, ReusedAlignerGivesTheSameResult) {
  const SE3 T(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.02, 0.01, 0.0));
  const Pair p = make_pair(T, 1.0, 0.0);
  PhotometricAligner a;
  const PhotometricAlignmentResult r1 = a.align(kCam, p.ref, p.depth, p.cur, SE3(), {});
  const PhotometricAlignmentResult r2 = a.align(kCam, p.ref, p.depth, p.cur, SE3(), {});
  const PhotometricAlignmentResult r3 = align_photometric(kCam, p.ref, p.depth, p.cur, SE3(), {});
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(r1.T_cur_ref.data()[i], r2.T_cur_ref.data()[i]);
    EXPECT_EQ(r1.T_cur_ref.data()[i], r3.T_cur_ref.data()[i]);
  }
}

TEST(PhotometricAlignment, NoDepthOrNoTextureIsNotOk) {
  const Pair p = make_pair(SE3(), 1.0, 0.0);
  const cv::Mat no_depth(480, 640, CV_32F, cv::Scalar(0));
  EXPECT_FALSE(align_photometric(kCam, p.ref, no_depth, p.cur, SE3(), {}).ok);
  const cv::Mat flat(480, 640, CV_8U, cv::Scalar(128));
  EXPECT_FALSE(align_photometric(kCam, flat, p.depth, flat, SE3(), {}).ok);
  EXPECT_THROW(align_photometric(kCam, p.ref, p.depth, cv::Mat(240, 320, CV_8U, cv::Scalar(0)), SE3(), {}), Error);
  PhotometricAlignmentOptions bad;
  bad.finest_level = 9;
  EXPECT_THROW(align_photometric(kCam, p.ref, p.depth, p.cur, SE3(), bad), Error);
}

}  // namespace
}  // namespace popslam

namespace popslam {
namespace {

// Real data: consecutive TUM fr3/cabinet keyframes with the GT depth, started
// from the true rotation and no translation (what the SLAM's vanishing
// points give it). The SLAM uses a result only when its rotation stays
// within 1.5 deg of the start; those must be right. Measured with the
// defaults: 38 of 57 pairs kept, 30 of them within 3 cm, the worst 4.7 cm
// (half resolution: 39, 34, 4.7 cm); the pairs' motions are 0.01-0.19 m.
TEST(PhotometricAlignment, CabinetPairsFromTheTrueRotation) {
  const Sequence seq = read_sequence(std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes");
  const Camera cam = load_camera("tum-fr3");
  PhotometricAligner aligner;
  int kept = 0, right = 0;
  double worst = 0;
  for (std::size_t k = 0; k + 1 < seq.frames.size(); ++k) {
    cv::Mat a, b;
    cv::cvtColor(load_rgb(seq.frames[k].rgb_path), a, cv::COLOR_BGR2GRAY);
    cv::cvtColor(load_rgb(seq.frames[k + 1].rgb_path), b, cv::COLOR_BGR2GRAY);
    const SE3 gt = seq.frames[k + 1].T_world_cam_gt->inverse() * *seq.frames[k].T_world_cam_gt;
    const SE3 start(Eigen::Matrix3d(gt.rotation()), Eigen::Vector3d::Zero());
    const PhotometricAlignmentResult r = aligner.align(cam, a, load_depth(seq.frames[k].depth_path), b, start, {});
    const double dR = Eigen::AngleAxisd(start.rotation().transpose() * r.T_cur_ref.rotation()).angle() * 180 / M_PI;
    if (!r.ok || dR > 1.5) continue;
    ++kept;
    const double e = (gt.inverse() * r.T_cur_ref).log().head<3>().norm();
    right += e < 0.03;
    worst = std::max(worst, e);
  }
  std::printf("cabinet direct alignment: %d pairs kept, %d within 3 cm, worst %.3f m\n", kept, right, worst);
  EXPECT_GE(kept, 30);
  EXPECT_GE(right, kept * 3 / 4);
  EXPECT_LT(worst, 0.10);  // a wrong basin is off by about the motion (0.1-0.2 m)
}

}  // namespace
}  // namespace popslam
