#include <gtest/gtest.h>

#include <random>

#include "popslam/geometry/plane.h"
#include "popslam/geometry/se3.h"
#include "test_util.h"

namespace popslam {

using Vec6 = Eigen::Matrix<double, 6, 1>;

TEST(SE3, ExpLogRoundTrip) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int i = 0; i < 200; ++i) {
    Vec6 xi;
    for (int k = 0; k < 6; ++k) xi(k) = u(rng);
    if (xi.tail<3>().norm() > 3.1) continue;
    const SE3 T = SE3::exp(xi);
    EXPECT_LT((T.log() - xi).norm(), 1e-9);
  }
}

// exp(log(T)) == T for rotations from zero to exactly pi, compared as 4x4
// matrices (the tangent is not unique at pi). 1e-9: a few hundred ulps of
// translations of size <= 10 through J_l^-1 J_l.
TEST(SE3, LogExpRoundTripIncludingNearZeroAndPi) {
  std::mt19937 rng(2);
  for (double angle : test::kTestAngles) {
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d w = test::rotvec(rng, angle);
      const SE3 T(so3_exp<double>(w), test::random_vec3(rng, 10.0));
      const Vec6 xi = T.log();
      EXPECT_LE(xi.tail<3>().norm(), M_PI + 1e-12);
      EXPECT_NEAR(xi.tail<3>().norm(), angle, 1e-9) << "angle " << angle;
      EXPECT_LT((SE3::exp(xi).matrix() - T.matrix()).norm(), 1e-9) << "angle " << angle;
    }
  }
}

TEST(SE3, ExactPiRotation) {
  // Rotation by exactly pi about z: quaternion (0, 0, 1, 0), w = 0.
  const SE3 T(Eigen::Quaterniond(0, 0, 0, 1), Eigen::Vector3d(1, 2, 3));
  const Vec6 xi = T.log();
  EXPECT_NEAR(xi.tail<3>().norm(), M_PI, 1e-15);
  EXPECT_LT((xi.tail<3>().cross(Eigen::Vector3d::UnitZ())).norm(), 1e-15);
  const Eigen::Matrix3d Rz = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  EXPECT_LT((SE3::exp(xi).rotation() - Rz).norm(), 1e-14);
  EXPECT_LT((SE3::exp(xi).translation() - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
}

TEST(SE3, AdjointIdentity) {
  std::mt19937 rng(3);
  for (int i = 0; i < 50; ++i) {
    const SE3 T = SE3::exp((Vec6() << test::random_vec3(rng, 3.0), test::rotvec(rng, 3.0 * i / 50)).finished());
    const Vec6 xi = (Vec6() << test::random_vec3(rng, 1.0), test::rotvec(rng, 1.0)).finished();
    const SE3 lhs = SE3::exp(T.adjoint() * xi);
    const SE3 rhs = T * SE3::exp(xi) * T.inverse();
    EXPECT_LT((lhs.matrix() - rhs.matrix()).norm(), 1e-12);
  }
}

TEST(SE3, ComposeInverseAndAction) {
  std::mt19937 rng(4);
  const SE3 A = SE3::exp((Vec6() << test::random_vec3(rng, 2.0), test::rotvec(rng, 1.2)).finished());
  const SE3 B = SE3::exp((Vec6() << test::random_vec3(rng, 2.0), test::rotvec(rng, 2.2)).finished());
  const Eigen::Vector3d p = test::random_vec3(rng, 5.0);
  EXPECT_LT((A * (B * p) - (A * B) * p).norm(), 1e-12);
  EXPECT_LT(((A * B).matrix() - A.matrix() * B.matrix()).norm(), 1e-12);
  EXPECT_LT((A.inverse() * (A * p) - p).norm(), 1e-12);
  EXPECT_LT((SE3(A.matrix()).matrix() - A.matrix()).norm(), 1e-15);
}

TEST(Plane, TransformRoundTrip) {
  const SE3 T(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())),
              Eigen::Vector3d(1, -2, 0.5));
  const Plane pw(Eigen::Vector3d(0, 0, 1), 0.0);
  const Plane pc = pw.transformed_to(T);
  EXPECT_LT(pc.transformed_from(T).error(pw).norm(), 1e-12);
}

}  // namespace popslam
