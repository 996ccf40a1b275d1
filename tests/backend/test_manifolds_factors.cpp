// Manifold invariants and analytic Jacobians vs central differences.
#include <gtest/gtest.h>

#include <random>

#include "popslam/backend/factors.h"
#include "popslam/backend/lie_jacobians.h"
#include "popslam/backend/manifolds.h"
#include "popslam/backend/plane_noise.h"

namespace popslam {
namespace {

using backend::Mat36;
using backend::Mat6;
using backend::Vec6;
using backend::odometry_error;
using backend::plane_measurement_error;
using backend::plane_prior_error;
using backend::pose_prior_error;

// Central differences with h = 1e-6 on O(1) functions: truncation ~h^2 and
// rounding ~eps/h ~ 1e-10, so 1e-6 absolute leaves a wide margin while still
// catching any wrong term (those are O(1)).
constexpr double kH = 1e-6;
constexpr double kJacTol = 1e-6;

SE3 random_pose(std::mt19937_64& rng, double t_scale = 2.0) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vec6 xi;
  xi << t_scale * g(rng), t_scale * g(rng), t_scale * g(rng), g(rng), g(rng), g(rng);
  return SE3::exp(xi);
}

Plane random_plane(std::mt19937_64& rng, double d_scale = 3.0) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Plane(Eigen::Vector3d(g(rng), g(rng), g(rng)), d_scale * g(rng));
}

TEST(PoseManifold, PlusZeroAndMinusInvertPlus) {
  std::mt19937_64 rng(1);
  backend::PoseManifold M;
  for (int i = 0; i < 20; ++i) {
    const SE3 T = random_pose(rng);
    Vec6 zero = Vec6::Zero(), d;
    double out[7];
    M.Plus(T.data(), zero.data(), out);
    for (int k = 0; k < 7; ++k) EXPECT_NEAR(out[k], T.data()[k], 1e-15);
    std::normal_distribution<double> g(0.0, 0.5);
    for (int k = 0; k < 6; ++k) d(k) = g(rng);
    M.Plus(T.data(), d.data(), out);
    Vec6 back;
    M.Minus(out, T.data(), back.data());
    EXPECT_LT((back - d).norm(), 1e-12);
    // MinusJacobian is a left inverse of PlusJacobian (required by the lift).
    const Mat6 I = backend::pose_minus_jacobian(T.data()) * backend::pose_plus_jacobian(T.data());
    EXPECT_LT((I - Mat6::Identity()).norm(), 1e-14);
  }
}

TEST(PoseManifold, PlusJacobianMatchesNumeric) {
  std::mt19937_64 rng(2);
  backend::PoseManifold M;
  const SE3 T = random_pose(rng);
  const Eigen::Matrix<double, 7, 6> J = backend::pose_plus_jacobian(T.data());
  for (int c = 0; c < 6; ++c) {
    Vec6 d = Vec6::Zero();
    double p[7], m[7];
    d(c) = kH;
    M.Plus(T.data(), d.data(), p);
    d(c) = -kH;
    M.Plus(T.data(), d.data(), m);
    for (int r = 0; r < 7; ++r) EXPECT_NEAR((p[r] - m[r]) / (2 * kH), J(r, c), kJacTol) << r << "," << c;
  }
}

TEST(PlaneManifold, InvariantsAndSignInvariance) {
  std::mt19937_64 rng(3);
  backend::PlaneManifold M;
  for (int i = 0; i < 20; ++i) {
    const Plane p = random_plane(rng);
    Eigen::Vector3d zero = Eigen::Vector3d::Zero(), d;
    double out[4];
    M.Plus(p.data(), zero.data(), out);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(out[k], p.data()[k], 1e-15);
    std::normal_distribution<double> g(0.0, 0.5);
    for (int k = 0; k < 3; ++k) d(k) = g(rng);
    M.Plus(p.data(), d.data(), out);
    Eigen::Vector3d back;
    M.Minus(out, p.data(), back.data());
    EXPECT_LT((back - d).norm(), 1e-12);
    // -y is the same plane: same Minus.
    const double neg[4] = {-out[0], -out[1], -out[2], -out[3]};
    M.Minus(neg, p.data(), back.data());
    EXPECT_LT((back - d).norm(), 1e-12);
    const Eigen::Matrix3d I = backend::plane_minus_jacobian(p.data()) * backend::plane_plus_jacobian(p.data());
    EXPECT_LT((I - Eigen::Matrix3d::Identity()).norm(), 1e-14);
  }
}

TEST(PlaneManifold, HalfAngleRetraction) {
  // A rotation of the 4-vector by angle phi on S^3 is |delta| = 2 phi: the
  // half-angle map, unlike Ceres's QuaternionManifold (full angle).
  backend::PlaneManifold M;
  const Plane p(Eigen::Vector3d(0, 0, 1), 0.0);
  const Eigen::Vector3d d(0.0, 0.0, 0.2);  // q(d) = (cos 0.1, 0, 0, sin 0.1)
  double out[4];
  M.Plus(p.data(), d.data(), out);
  const double dot = p.coeffs().dot(Eigen::Vector4d(out[0], out[1], out[2], out[3]));
  EXPECT_NEAR(std::acos(dot), 0.1, 1e-12);
}

// ---- Tangent Jacobians vs central differences through the manifolds.

void check_plane_jacobians(const SE3& T, const Plane& pw, const Plane& z, PlaneErrorModel model) {
  Mat36 Jx;
  Eigen::Matrix3d Jp;
  plane_measurement_error(T, pw, z, model, &Jx, &Jp);
  for (int c = 0; c < 6; ++c) {
    Vec6 d = Vec6::Zero();
    d(c) = kH;
    const Eigen::Vector3d ep = plane_measurement_error(T * SE3::exp(d), pw, z, model);
    const Eigen::Vector3d em = plane_measurement_error(T * SE3::exp(-d), pw, z, model);
    const Eigen::Vector3d num = (ep - em) / (2 * kH);
    EXPECT_LT((num - Jx.col(c)).norm(), kJacTol * (1 + num.norm())) << "pose col " << c << " " << enum_name(model);
  }
  for (int c = 0; c < 3; ++c) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(c) = kH;
    const Eigen::Vector3d ep = plane_measurement_error(T, pw.retract(d), z, model);
    const Eigen::Vector3d em = plane_measurement_error(T, pw.retract(-d), z, model);
    const Eigen::Vector3d num = (ep - em) / (2 * kH);
    EXPECT_LT((num - Jp.col(c)).norm(), kJacTol * (1 + num.norm())) << "plane col " << c << " " << enum_name(model);
  }
}

TEST(PlaneMeasurementFactor, JacobiansRandom) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0.0, 0.2);
  for (int i = 0; i < 30; ++i) {
    const SE3 T = random_pose(rng);
    const Plane pw = random_plane(rng);
    // Measurement near the prediction (the operating regime) and a far one.
    const Plane h = pw.transformed_to(T);
    const Plane z_near = h.retract(Eigen::Vector3d(g(rng), g(rng), g(rng)));
    const Plane z_far = random_plane(rng);
    for (PlaneErrorModel m : {PlaneErrorModel::kQuaternion, PlaneErrorModel::kNormalOffset}) {
      check_plane_jacobians(T, pw, z_near, m);
      if (m == PlaneErrorModel::kQuaternion) check_plane_jacobians(T, pw, z_far, m);
    }
  }
}

TEST(PlaneMeasurementFactor, JacobiansDegenerate) {
  std::mt19937_64 rng(5);
  for (PlaneErrorModel m : {PlaneErrorModel::kQuaternion, PlaneErrorModel::kNormalOffset}) {
    // Plane through the camera centre (d_c = 0 exactly).
    SE3 T = random_pose(rng);
    const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, 0.9).normalized();
    const Plane through = Plane::from_point_normal(T.translation(), n);
    check_plane_jacobians(T, through, through.transformed_to(T).retract(Eigen::Vector3d(0.01, 0.02, -0.01)), m);
    // Grazing: the optical axis (camera z) lies in the plane.
    const Eigen::Vector3d axis = T.rotation().col(2), side = T.rotation().col(0);
    const Plane grazing = Plane::from_point_normal(T.translation() + 2.0 * side, side.cross(axis).cross(axis));
    check_plane_jacobians(T, grazing, grazing.transformed_to(T), m);
    // Zero error exactly (Log at the identity).
    const Plane pw = random_plane(rng);
    check_plane_jacobians(T, pw, pw.transformed_to(T), m);
    // Far plane (d = 50 m), where the S^3 metric is flat in the offset.
    const Plane far(Eigen::Vector3d(0, 1, 0), -50.0);
    check_plane_jacobians(T, far, far.transformed_to(T).retract(Eigen::Vector3d(0.001, 0, 0.002)), m);
  }
}

TEST(PlaneMeasurementFactor, SignInvariant) {
  std::mt19937_64 rng(6);
  const SE3 T = random_pose(rng);
  const Plane pw = random_plane(rng);
  const Plane z = pw.transformed_to(T).retract(Eigen::Vector3d(0.05, -0.03, 0.02));
  const Plane z_neg(Eigen::Vector4d(-z.coeffs()));
  const Plane pw_neg(Eigen::Vector4d(-pw.coeffs()));
  for (PlaneErrorModel m : {PlaneErrorModel::kQuaternion, PlaneErrorModel::kNormalOffset}) {
    Mat36 Jx1, Jx2, Jx3;
    Eigen::Matrix3d Jp1, Jp2, Jp3;
    const Eigen::Vector3d e1 = plane_measurement_error(T, pw, z, m, &Jx1, &Jp1);
    const Eigen::Vector3d e2 = plane_measurement_error(T, pw, z_neg, m, &Jx2, &Jp2);
    const Eigen::Vector3d e3 = plane_measurement_error(T, pw_neg, z, m, &Jx3, &Jp3);
    EXPECT_GT(e1.norm(), 1e-3);
    EXPECT_LT((e1 - e2).norm(), 1e-12);
    EXPECT_LT((e1 - e3).norm(), 1e-12);
    EXPECT_LT((Jx1 - Jx2).norm(), 1e-10);
    EXPECT_LT((Jx1 - Jx3).norm(), 1e-10);
    EXPECT_LT((Jp1 - Jp2).norm(), 1e-10);
    // The plane tangent of -pi is the same plane motion: same Jacobian.
    EXPECT_LT((Jp1 - Jp3).norm(), 1e-10);
  }
}

TEST(OdometryFactor, Jacobians) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 20; ++i) {
    const SE3 Ta = random_pose(rng), Tb = random_pose(rng);
    // Z near the true relative pose (operating regime) and a random one.
    const SE3 Z = (i % 2) ? random_pose(rng) : Ta.inverse() * Tb * SE3::exp(Vec6::Constant(0.05));
    Mat6 Ja, Jb;
    odometry_error(Ta, Tb, Z, &Ja, &Jb);
    for (int c = 0; c < 6; ++c) {
      Vec6 d = Vec6::Zero();
      d(c) = kH;
      const Vec6 na = (odometry_error(Ta * SE3::exp(d), Tb, Z) - odometry_error(Ta * SE3::exp(-d), Tb, Z)) / (2 * kH);
      const Vec6 nb = (odometry_error(Ta, Tb * SE3::exp(d), Z) - odometry_error(Ta, Tb * SE3::exp(-d), Z)) / (2 * kH);
      EXPECT_LT((na - Ja.col(c)).norm(), 1e-5 * (1 + na.norm())) << i << " a col " << c;
      EXPECT_LT((nb - Jb.col(c)).norm(), 1e-5 * (1 + nb.norm())) << i << " b col " << c;
    }
  }
}

TEST(PriorFactors, Jacobians) {
  std::mt19937_64 rng(8);
  for (int i = 0; i < 10; ++i) {
    const SE3 T = random_pose(rng), P = random_pose(rng);
    Mat6 J;
    pose_prior_error(T, P, &J);
    for (int c = 0; c < 6; ++c) {
      Vec6 d = Vec6::Zero();
      d(c) = kH;
      const Vec6 num = (pose_prior_error(T * SE3::exp(d), P) - pose_prior_error(T * SE3::exp(-d), P)) / (2 * kH);
      EXPECT_LT((num - J.col(c)).norm(), 1e-5 * (1 + num.norm()));
    }
    const Plane p = random_plane(rng), q = random_plane(rng);
    Eigen::Matrix3d Jp;
    plane_prior_error(p, q, &Jp);
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d(c) = kH;
      const Eigen::Vector3d num = (plane_prior_error(p.retract(d), q) - plane_prior_error(p.retract(-d), q)) / (2 * kH);
      EXPECT_LT((num - Jp.col(c)).norm(), 1e-5 * (1 + num.norm()));
    }
  }
}

TEST(CostFunctions, AmbientJacobianLiftsToTangent) {
  // Ceres multiplies our ambient Jacobian by PlusJacobian: the product must be
  // L * J_tangent, for the pose and the plane block.
  std::mt19937_64 rng(9);
  const SE3 T = random_pose(rng);
  const Plane pw = random_plane(rng);
  const Plane z = pw.transformed_to(T).retract(Eigen::Vector3d(0.02, 0.01, -0.03));
  const Eigen::Matrix3d L = plane_sqrt_information(z, 0.02, 0.05, PlaneErrorModel::kQuaternion);
  backend::PlaneMeasurementCost cost(z, L, PlaneErrorModel::kQuaternion);
  const double* params[2] = {T.data(), pw.data()};
  double r[3];
  Eigen::Matrix<double, 3, 7, Eigen::RowMajor> A;
  Eigen::Matrix<double, 3, 4, Eigen::RowMajor> B;
  double* jac[2] = {A.data(), B.data()};
  ASSERT_TRUE(cost.Evaluate(params, r, jac));
  Mat36 Jx;
  Eigen::Matrix3d Jp;
  const Eigen::Vector3d e = plane_measurement_error(T, pw, z, PlaneErrorModel::kQuaternion, &Jx, &Jp);
  EXPECT_LT((Eigen::Map<Eigen::Vector3d>(r) - L * e).norm(), 1e-12);
  EXPECT_LT((A * backend::pose_plus_jacobian(T.data()) - L * Jx).norm(), 1e-9 * L.norm());
  EXPECT_LT((B * backend::plane_plus_jacobian(pw.data()) - L * Jp).norm(), 1e-9 * L.norm());
}

TEST(PlaneNoise, SqrtInformationMatchesPhysicalSigmas) {
  // A physical perturbation of (angle a along b1, offset dd) must have
  // whitened norm^2 = (a/sa)^2 + (dd/so)^2 for both error models (first order).
  const Plane z = Plane::from_point_normal(Eigen::Vector3d(0, 0, 3.0), Eigen::Vector3d(0.1, -0.2, -1.0));
  const double sa = 0.02, so = 0.05;
  const Eigen::Matrix<double, 3, 2> B = backend::tangent_basis(z.normal());
  const double a = 1e-4, dd = 2e-4;
  const Plane zp(Eigen::Vector3d((z.normal() + a * B.col(0)).normalized()), z.offset() + dd);
  const double expect = std::pow(a / sa, 2) + std::pow(dd / so, 2);
  for (PlaneErrorModel m : {PlaneErrorModel::kQuaternion, PlaneErrorModel::kNormalOffset}) {
    const Eigen::Matrix3d L = plane_sqrt_information(z, sa, so, m);
    const Eigen::Vector3d e = plane_measurement_error(SE3(), zp, z, m);
    // Second-order terms are ~|p|^2 relative: 1e-3 relative is ample.
    EXPECT_NEAR((L * e).squaredNorm(), expect, 1e-3 * expect) << enum_name(m);
  }
  PlaneNoiseOptions n;
  EXPECT_NEAR(n.sigma_offset(4.0), 0.02 + 0.01 * 16, 1e-12);
  EXPECT_NEAR(n.sigma_angle(100.0), (1.0 + 0.5 * 10.0) * M_PI / 180, 1e-12);  // clamped to 10 m
}

TEST(SE3Jacobians, LeftJacobianInverse) {
  std::mt19937_64 rng(10);
  for (double scale : {1e-5, 1e-2, 1.0}) {
    std::normal_distribution<double> g(0.0, scale);
    Vec6 xi;
    for (int k = 0; k < 6; ++k) xi(k) = g(rng);
    const Mat6 I = backend::se3_left_jacobian(xi) * backend::se3_left_jacobian_inv(xi);
    EXPECT_LT((I - Mat6::Identity()).norm(), 1e-12);
    // Exp(xi + d) ~ Exp(J_l d) Exp(xi)
    Vec6 d = Vec6::Zero();
    d(3) = 1e-6;
    d(0) = 2e-6;
    const SE3 lhs = SE3::exp(xi + d), rhs = SE3::exp(backend::se3_left_jacobian(xi) * d) * SE3::exp(xi);
    EXPECT_LT((lhs.inverse() * rhs).log().norm(), 1e-10);
  }
}

}  // namespace
}  // namespace popslam
