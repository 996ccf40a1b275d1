#include <gtest/gtest.h>

#include <random>

#include "popslam/geometry/sim3.h"
#include "test_util.h"

namespace popslam {

using Vec7 = Eigen::Matrix<double, 7, 1>;

Vec7 make_xi(const Eigen::Vector3d& rho, const Eigen::Vector3d& omega, double sigma) {
  Vec7 xi;
  xi << rho, omega, sigma;
  return xi;
}

// Reference W(omega, sigma) = int_0^1 e^(sigma tau) exp(tau [omega]x) dtau by
// composite Simpson with 4000 intervals: error <= h^4/180 max|f''''| with
// |f''''| <= e^|sigma| |sigma + i|omega||^4 < 8e3 here, i.e. < 3e-13.
Eigen::Matrix3d W_reference(const Eigen::Vector3d& omega, double sigma) {
  const int n = 4000;
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (int i = 0; i <= n; ++i) {
    const double tau = double(i) / n;
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    sum += w * std::exp(sigma * tau) * so3_exp<double>(Eigen::Vector3d(tau * omega)).toRotationMatrix();
  }
  return sum / (3.0 * n);
}

TEST(Sim3, TranslationJacobianMatchesIntegralInEveryBranch) {
  std::mt19937 rng(11);
  // Covers the |z| < 1 series, sigma-series with large |omega|, tiny |omega|
  // with large |sigma| and the general closed form, plus both boundaries.
  const double sigmas[] = {0.0, 1e-9, -1e-5, 0.3, -0.7, 0.999, 1.0, 1.5, -2.0, 3.0};
  for (double angle : test::kTestAngles)
    for (double sigma : sigmas) {
      const Eigen::Vector3d w = test::rotvec(rng, angle);
      const Eigen::Matrix3d W = Sim3::translation_jacobian(w, sigma);
      EXPECT_LT((W - W_reference(w, sigma)).norm(), 1e-12) << "angle " << angle << " sigma " << sigma;
    }
}

TEST(Sim3, ReducesToSE3AtUnitScale) {
  std::mt19937 rng(12);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d rho = test::random_vec3(rng, 2.0), w = test::rotvec(rng, 0.15 * i);
    Eigen::Matrix<double, 6, 1> xi6;
    xi6 << rho, w;
    EXPECT_LT((Sim3::exp(make_xi(rho, w, 0.0)).matrix() - SE3::exp(xi6).matrix()).norm(), 1e-13);
  }
}

// exp(log(S)) == S for rotations from zero to exactly pi and log-scales from
// zero to +-2; 1e-9 allows W^-1 conditioning near pi with |t| <= 10.
TEST(Sim3, LogExpRoundTripIncludingNearZeroAndPi) {
  std::mt19937 rng(13);
  const double sigmas[] = {0.0, 1e-10, -1e-6, 0.2, -0.9, 1.3, -2.0};
  for (double angle : test::kTestAngles)
    for (double sigma : sigmas)
      for (int i = 0; i < 3; ++i) {
        const Sim3 S(so3_exp<double>(test::rotvec(rng, angle)), test::random_vec3(rng, 10.0), std::exp(sigma));
        const Vec7 xi = S.log();
        EXPECT_NEAR(xi(6), sigma, 1e-14);
        EXPECT_NEAR(xi.segment<3>(3).norm(), angle, 1e-9);
        EXPECT_LT((Sim3::exp(xi).matrix() - S.matrix()).norm(), 1e-9) << "angle " << angle << " sigma " << sigma;
      }
}

TEST(Sim3, ExpLogRoundTripOnTangent) {
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int i = 0; i < 200; ++i) {
    const Vec7 xi = make_xi(test::random_vec3(rng, 3.0), test::rotvec(rng, std::abs(u(rng)) * 1.5), u(rng));
    EXPECT_LT((Sim3::exp(xi).log() - xi).norm(), 1e-10);
  }
}

TEST(Sim3, ExactPiRotation) {
  const Sim3 S(Eigen::Quaterniond(0, 1, 0, 0), Eigen::Vector3d(-1, 4, 2), 2.5);
  const Vec7 xi = S.log();
  EXPECT_NEAR(xi.segment<3>(3).norm(), M_PI, 1e-15);
  const Eigen::Matrix3d Rx = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Sim3 back = Sim3::exp(xi);
  EXPECT_LT((back.rotation() - Rx).norm(), 1e-14);
  EXPECT_NEAR(back.scale(), 2.5, 1e-14);
  EXPECT_LT((back.translation() - Eigen::Vector3d(-1, 4, 2)).norm(), 1e-12);
}

TEST(Sim3, ComposeInverseActionAndMatrices) {
  std::mt19937 rng(15);
  const Sim3 A = Sim3::exp(make_xi(test::random_vec3(rng, 2.0), test::rotvec(rng, 1.1), 0.4));
  const Sim3 B = Sim3::exp(make_xi(test::random_vec3(rng, 2.0), test::rotvec(rng, 2.9), -0.8));
  const Eigen::Vector3d p = test::random_vec3(rng, 5.0);
  EXPECT_LT((A * (B * p) - (A * B) * p).norm(), 1e-12);
  EXPECT_LT(((A * B).matrix() - A.matrix() * B.matrix()).norm(), 1e-12);
  EXPECT_LT(((A * A.inverse()).matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-14);
  EXPECT_LT((A.inverse() * (A * p) - p).norm(), 1e-12);
  EXPECT_NEAR((A * p - A * Eigen::Vector3d::Zero()).norm(), A.scale() * p.norm(), 1e-12);
  // Matrix round trip recovers scale and rotation.
  const Sim3 M(A.matrix());
  EXPECT_NEAR(M.scale(), A.scale(), 1e-14);
  EXPECT_LT((M.matrix() - A.matrix()).norm(), 1e-14);
  // From SE3 + scale.
  const SE3 T = A.se3();
  const Sim3 C(T, 3.0);
  EXPECT_LT((C * p - (3.0 * (T.rotation() * p) + T.translation())).norm(), 1e-12);
  EXPECT_LT((C.se3().matrix() - T.matrix()).norm(), 1e-15);
  // Raw parameter block [qx qy qz qw tx ty tz s].
  const Sim3 D = Sim3::from_data(C.data());
  EXPECT_EQ(D.data()[7], 3.0);
  EXPECT_TRUE(D.matrix() == C.matrix());
}

TEST(Sim3, AdjointIdentity) {
  std::mt19937 rng(16);
  for (int i = 0; i < 50; ++i) {
    const Sim3 S = Sim3::exp(make_xi(test::random_vec3(rng, 3.0), test::rotvec(rng, 3.0 * i / 50), 0.04 * i - 1.0));
    const Vec7 xi = make_xi(test::random_vec3(rng, 1.0), test::rotvec(rng, 1.0), 0.5);
    const Sim3 lhs = Sim3::exp(S.adjoint() * xi);
    const Sim3 rhs = S * Sim3::exp(xi) * S.inverse();
    EXPECT_LT((lhs.matrix() - rhs.matrix()).norm(), 1e-11);
  }
}

}  // namespace popslam
