// LO-RANSAC PnP (odometry/pnp_ransac.h) on generated correspondences with a
// known pose, outliers and pixel noise.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <opencv2/calib3d.hpp>

#include "popslam/core/error.h"
#include "popslam/odometry/pnp_ransac.h"

namespace popslam {
namespace {

const Camera kCam(525, 525, 319.5, 239.5, 640, 480);

struct Data {
  SE3 T;  // T_cam_world
  std::vector<Eigen::Vector3d> X;
  std::vector<Eigen::Vector2d> x;
  std::vector<bool> outlier;
};

// Points on two planes 1.5-4 m in front (a floor and a wall, as the pop-up
// gives), a fraction replaced by random pixels.
Data make(int n, double outlier_fraction, double noise_px, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  std::normal_distribution<double> N(0, 1);
  Data d;
  d.T = SE3(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d(0.2, 1, 0.1).normalized())),
            Eigen::Vector3d(0.15, -0.05, 0.1));
  while (static_cast<int>(d.X.size()) < n) {
    const bool floor = d.X.size() % 2 == 0;
    const Eigen::Vector3d P = floor ? Eigen::Vector3d(U(rng), 1.0, 2.75 + 1.25 * U(rng))
                                    : Eigen::Vector3d(U(rng), 0.8 * U(rng), 4.0);
    const auto uv = kCam.project(d.T.rotation() * P + d.T.translation());
    if (!uv) continue;
    const bool out = static_cast<double>(d.X.size()) < outlier_fraction * n;
    d.X.push_back(P);
    d.x.push_back(out ? Eigen::Vector2d(320 + 300 * U(rng), 240 + 220 * U(rng))
                      : Eigen::Vector2d(*uv + noise_px * Eigen::Vector2d(N(rng), N(rng))));
    d.outlier.push_back(out);
  }
  return d;
}

double rotation_error_deg(const SE3& a, const SE3& b) {
  return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle() * 180 / M_PI;
}

TEST(PnpRansac, ExactDataWithHalfOutliers) {
  const Data d = make(80, 0.5, 0.0, 3);
  const PnpRansacResult r = pnp_ransac(kCam, d.X, d.x, {});
  ASSERT_TRUE(r.ok);
  // Noise-free inliers: the pose is exact up to the solver's arithmetic.
  EXPECT_LT(rotation_error_deg(r.T_cam_world, d.T), 1e-6);
  EXPECT_LT((r.T_cam_world.translation() - d.T.translation()).norm(), 1e-8);
  // Every true inlier found; a random outlier pixel lands within 3 px of
  // its true projection with probability ~ pi 9 / (600 * 440) per point.
  int true_in = 0, false_in = 0;
  for (int i : r.inliers) (d.outlier[static_cast<std::size_t>(i)] ? false_in : true_in)++;
  EXPECT_EQ(true_in, 40);
  EXPECT_LE(false_in, 1);
}

// Least-squares pose on the true inliers (the oracle a robust estimator
// can at best match): OpenCV's iterative PnP from the true pose.
SE3 oracle(const Data& d) {
  std::vector<cv::Point3d> X;
  std::vector<cv::Point2d> x;
  for (std::size_t i = 0; i < d.X.size(); ++i)
    if (!d.outlier[i]) {
      X.emplace_back(d.X[i].x(), d.X[i].y(), d.X[i].z());
      x.emplace_back(d.x[i].x(), d.x[i].y());
    }
  const cv::Matx33d K(kCam.fx(), 0, kCam.cx(), 0, kCam.fy(), kCam.cy(), 0, 0, 1);
  cv::Matx33d R0;
  const Eigen::Matrix3d R = d.T.rotation();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R0(r, c) = R(r, c);
  cv::Mat rvec, tvec = (cv::Mat_<double>(3, 1) << d.T.translation().x(), d.T.translation().y(), d.T.translation().z());
  cv::Rodrigues(R0, rvec);
  cv::solvePnP(X, x, K, cv::noArray(), rvec, tvec, true, cv::SOLVEPNP_ITERATIVE);
  cv::Matx33d Rm;
  cv::Rodrigues(rvec, Rm);
  Eigen::Matrix3d Re;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Re(r, c) = Rm(r, c);
  return SE3(Re, Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
}

TEST(PnpRansac, NoisyPixelsGiveTheLeastSquaresAccuracy) {
  // 1 px noise, 40 % outliers: the result matches the least-squares pose of
  // the true inliers (it refits on nearly the same set; a 3-point pose
  // without the refit was measured 2-7x further from the truth).
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    const Data d = make(100, 0.4, 1.0, seed);
    const PnpRansacResult r = pnp_ransac(kCam, d.X, d.x, {});
    ASSERT_TRUE(r.ok);
    const SE3 o = oracle(d);
    const double er = rotation_error_deg(r.T_cam_world, d.T), eo = rotation_error_deg(o, d.T);
    const double et = (r.T_cam_world.translation() - d.T.translation()).norm(),
                 eto = (o.translation() - d.T.translation()).norm();
    std::printf("seed %u: %.4f deg %.5f m (least squares on the true inliers: %.4f deg %.5f m)\n", seed, er, et, eo, eto);
    // A few inliers with 3-sigma noise may fall outside the 3 px gate (and a
    // stray outlier inside): small changes of the fit, bounded here by 20 %
    // of the oracle's error plus 0.02 deg / 1 mm.
    EXPECT_LT(er, 1.2 * eo + 0.02) << seed;
    EXPECT_LT(et, 1.2 * eto + 0.001) << seed;
    int false_in = 0;
    for (int i : r.inliers) false_in += d.outlier[static_cast<std::size_t>(i)];
    EXPECT_GE(static_cast<int>(r.inliers.size()) - false_in, 55) << seed;  // 1 px noise: 99 % within 3 px
  }
}

// All points on one plane (a single wall or cabinet face, the common case
// of pop-up depth): the planar pose ambiguity of minimal samples is resolved
// by scoring every AP3P solution over all points.
TEST(PnpRansac, SinglePlaneScene) {
  for (unsigned seed : {5u, 6u, 7u}) {
    Data d = make(90, 0.3, 0.5, seed);
    // Move every point onto the wall z = 3.5 along its viewing ray from the
    // origin, then re-project the inliers.
    std::mt19937 rng(seed);
    std::normal_distribution<double> N(0, 0.5);
    for (std::size_t i = 0; i < d.X.size(); ++i) {
      d.X[i] *= 3.5 / d.X[i].z();
      if (d.outlier[i]) continue;
      const auto uv = kCam.project(d.T.rotation() * d.X[i] + d.T.translation());
      ASSERT_TRUE(uv.has_value());
      d.x[i] = *uv + Eigen::Vector2d(N(rng), N(rng));
    }
    const PnpRansacResult r = pnp_ransac(kCam, d.X, d.x, {});
    ASSERT_TRUE(r.ok) << seed;
    const SE3 o = oracle(d);
    const double er = rotation_error_deg(r.T_cam_world, d.T), eo = rotation_error_deg(o, d.T);
    const double et = (r.T_cam_world.translation() - d.T.translation()).norm(),
                 eto = (o.translation() - d.T.translation()).norm();
    std::printf("plane seed %u: %.4f deg %.5f m (least squares on the true inliers: %.4f deg %.5f m)\n", seed, er, et,
                eo, eto);
    // Same bound as NoisyPixelsGiveTheLeastSquaresAccuracy.
    EXPECT_LT(er, 1.2 * eo + 0.02) << seed;
    EXPECT_LT(et, 1.2 * eto + 0.001) << seed;
  }
}

TEST(PnpRansac, SameInputSameOutput) {
  const Data d = make(60, 0.3, 1.0, 9);
  const PnpRansacResult a = pnp_ransac(kCam, d.X, d.x, {}), b = pnp_ransac(kCam, d.X, d.x, {});
  ASSERT_TRUE(a.ok);
  EXPECT_EQ(a.inliers, b.inliers);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(a.T_cam_world.data()[i], b.T_cam_world.data()[i]);
}

TEST(PnpRansac, TooFewOrMismatchedPoints) {
  const Data d = make(3, 0.0, 0.0, 5);
  EXPECT_FALSE(pnp_ransac(kCam, d.X, d.x, {}).ok);
  std::vector<Eigen::Vector2d> fewer(d.x.begin(), d.x.begin() + 2);
  EXPECT_THROW(pnp_ransac(kCam, d.X, fewer, {}), Error);
  // Collinear points: no pose, no NaN.
  std::vector<Eigen::Vector3d> line;
  std::vector<Eigen::Vector2d> px;
  for (int i = 0; i < 20; ++i) {
    line.emplace_back(0.1 * i - 1, 0.2, 3.0);
    px.push_back(*kCam.project(line.back()));
  }
  const PnpRansacResult r = pnp_ransac(kCam, line, px, {});
  if (r.ok) {
    for (int i = 0; i < 7; ++i) EXPECT_TRUE(std::isfinite(r.T_cam_world.data()[i]));
  }
}

}  // namespace
}  // namespace popslam
