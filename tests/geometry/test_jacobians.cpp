// Every analytic Jacobian of geometry/ against a central-difference twin.
// Step 1e-6: truncation error ~ h^2 |f'''| ~ 1e-12 and round-off ~ 1e-16/h
// ~ 1e-10 relative to the values (|p|, |t| <= ~10), hence tolerances 1e-7.
#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "popslam/geometry/plane_jacobians.h"
#include "popslam/geometry/point_jacobians.h"
#include "popslam/geometry/sim3.h"
#include "test_util.h"

namespace popslam {

template <int M, int N>
Eigen::Matrix<double, M, N> numeric_jacobian(
    const std::function<Eigen::Matrix<double, M, 1>(const Eigen::Matrix<double, N, 1>&)>& f) {
  const double h = 1e-6;
  Eigen::Matrix<double, M, N> J;
  for (int k = 0; k < N; ++k) {
    Eigen::Matrix<double, N, 1> d = Eigen::Matrix<double, N, 1>::Zero();
    d(k) = h;
    J.col(k) = (f(d) - f(-d)) / (2 * h);
  }
  return J;
}

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Vec7 = Eigen::Matrix<double, 7, 1>;

SE3 random_se3(std::mt19937& rng, double angle) {
  return SE3::exp((Vec6() << test::random_vec3(rng, 5.0), test::rotvec(rng, angle)).finished());
}

TEST(PointJacobians, SE3MatchesNumeric) {
  std::mt19937 rng(41);
  for (double angle : test::kTestAngles) {
    const SE3 T = random_se3(rng, angle);
    const Eigen::Vector3d p = test::random_vec3(rng, 10.0);
    const auto Jxi = numeric_jacobian<3, 6>([&](const Vec6& xi) { return Eigen::Vector3d(T * SE3::exp(xi) * p); });
    EXPECT_LT((d_transform_point_d_xi(T, p) - Jxi).norm(), 1e-7) << "angle " << angle;
    const auto Jp = numeric_jacobian<3, 3>([&](const Eigen::Vector3d& dp) { return Eigen::Vector3d(T * (p + dp)); });
    EXPECT_LT((d_transform_point_d_p(T) - Jp).norm(), 1e-7);
  }
}

TEST(PointJacobians, Sim3MatchesNumeric) {
  std::mt19937 rng(42);
  for (double angle : test::kTestAngles) {
    Vec7 x;
    x << test::random_vec3(rng, 5.0), test::rotvec(rng, angle), 0.6;
    const Sim3 S = Sim3::exp(x);
    const Eigen::Vector3d p = test::random_vec3(rng, 10.0);
    const auto Jxi = numeric_jacobian<3, 7>([&](const Vec7& xi) { return Eigen::Vector3d(S * Sim3::exp(xi) * p); });
    EXPECT_LT((d_transform_point_d_xi(S, p) - Jxi).norm(), 1e-7) << "angle " << angle;
    const auto Jp = numeric_jacobian<3, 3>([&](const Eigen::Vector3d& dp) { return Eigen::Vector3d(S * (p + dp)); });
    EXPECT_LT((d_transform_point_d_p(S) - Jp).norm(), 1e-7);
  }
}

// Exactly the expression documented in plane_jacobians.h:
// e(xi, delta) = h(T exp(xi), pi (+) delta).error(h(T, pi)).
TEST(PlaneJacobians, TransformMatchesNumeric) {
  std::mt19937 rng(43);
  std::uniform_real_distribution<double> off(-4.0, 4.0);
  for (double angle : test::kTestAngles) {
    for (int i = 0; i < 4; ++i) {
      const SE3 T = random_se3(rng, angle);
      // i == 0: plane through the origin (q(pi) has w = 0); i == 3: negated sign.
      Plane pi(test::random_unit(rng), i == 0 ? 0.0 : off(rng));
      if (i == 3) pi = Plane(Eigen::Vector4d(-pi.coeffs()));
      Eigen::Matrix<double, 3, 6> J_pose;
      Eigen::Matrix3d J_plane;
      const Plane h0 = plane_transform_with_jacobians(pi, T, &J_pose, &J_plane);
      EXPECT_LT(h0.error(pi.transformed_to(T)).norm(), 1e-15);
      const auto Nxi = numeric_jacobian<3, 6>(
          [&](const Vec6& xi) { return Eigen::Vector3d(pi.transformed_to(T * SE3::exp(xi)).error(h0)); });
      const auto Nd = numeric_jacobian<3, 3>(
          [&](const Eigen::Vector3d& d) { return Eigen::Vector3d(pi.retract(d).transformed_to(T).error(h0)); });
      EXPECT_LT((J_pose - Nxi).norm(), 1e-7) << "angle " << angle << " i " << i;
      EXPECT_LT((J_plane - Nd).norm(), 1e-7) << "angle " << angle << " i " << i;
      // First-order meaning: h0.retract(J dx) matches the perturbed plane to O(|dx|^2).
      Vec6 dxi;
      dxi << test::random_vec3(rng, 1e-5), test::random_vec3(rng, 1e-5);
      EXPECT_LT(h0.retract(J_pose * dxi).error(pi.transformed_to(T * SE3::exp(dxi))).norm(), 1e-7);
    }
  }
}

TEST(PlaneJacobians, MeasurementResidualMatchesNumeric) {
  std::mt19937 rng(44);
  const double residual_sizes[] = {0.0, 1e-6, 0.05, 0.5, 2.0};
  for (double rs : residual_sizes) {
    for (int i = 0; i < 5; ++i) {
      const SE3 T_world_cam = random_se3(rng, 3.0);
      const Plane pw(test::random_unit(rng), 2.0 * i - 4.0);
      const Plane truth = pw.transformed_to(T_world_cam);
      Plane z = truth.retract(test::rotvec(rng, rs));
      if (i % 2) z = Plane(Eigen::Vector4d(-z.coeffs()));  // measured with the other sign
      Eigen::Matrix<double, 3, 6> J_pose;
      Eigen::Matrix3d J_plane;
      const Eigen::Vector3d r = plane_measurement_residual(pw, T_world_cam, z, &J_pose, &J_plane);
      EXPECT_LT((r - truth.error(z)).norm(), 1e-15);
      EXPECT_NEAR(r.norm(), rs, 1e-9);
      const auto Nxi = numeric_jacobian<3, 6>(
          [&](const Vec6& xi) { return Eigen::Vector3d(pw.transformed_to(T_world_cam * SE3::exp(xi)).error(z)); });
      const auto Nd = numeric_jacobian<3, 3>(
          [&](const Eigen::Vector3d& d) { return Eigen::Vector3d(pw.retract(d).transformed_to(T_world_cam).error(z)); });
      EXPECT_LT((J_pose - Nxi).norm(), 1e-7) << "residual " << rs;
      EXPECT_LT((J_plane - Nd).norm(), 1e-7) << "residual " << rs;
    }
  }
  // Null Jacobian pointers are allowed.
  EXPECT_NEAR(plane_measurement_residual(Plane(), SE3(), Plane(), nullptr, nullptr).norm(), 0.0, 1e-15);
}

}  // namespace popslam
