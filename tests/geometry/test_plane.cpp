#include <gtest/gtest.h>

#include <random>

#include "popslam/core/error.h"
#include "popslam/geometry/plane.h"
#include "popslam/geometry/plane_ransac.h"
#include "popslam/geometry/se3.h"
#include "test_util.h"

namespace popslam {

using Vec6 = Eigen::Matrix<double, 6, 1>;

Plane random_plane(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  return Plane(test::random_unit(rng), u(rng));
}

SE3 random_pose(std::mt19937& rng, double max_angle) {
  std::uniform_real_distribution<double> u(0.0, max_angle);
  return SE3::exp((Vec6() << test::random_vec3(rng, 4.0), test::rotvec(rng, u(rng))).finished());
}

TEST(Plane, StoredNormalisedAndAsQuaternion) {
  const Plane p(Eigen::Vector4d(0, 0, 2, -4));  // z = 2 at any scale
  EXPECT_NEAR(p.coeffs().norm(), 1.0, 1e-15);
  EXPECT_LT((p.normal() - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_NEAR(p.offset(), -2.0, 1e-15);
  const Eigen::Quaterniond q = p.quaternion();
  EXPECT_EQ(q.w(), p.coeffs()(3));  // q = d + a i + b j + c k
  EXPECT_EQ(q.z(), p.coeffs()(2));
  EXPECT_LT(Plane::from_quaternion(q).error(p).norm(), 1e-15);
}

TEST(Plane, RetractZeroIsIdentity) {
  std::mt19937 rng(21);
  for (int i = 0; i < 50; ++i) {
    const Plane x = random_plane(rng);
    const Plane y = x.retract(Eigen::Vector3d::Zero());
    EXPECT_LT((y.coeffs() - x.coeffs()).norm(), 1e-15);
    EXPECT_LT(y.error(x).norm(), 1e-15);
  }
}

// boxminus(boxplus(b, d), b) == d for |d| < pi, including tiny d (series
// branch) and |d| close to pi; 1e-9 covers atan2 conditioning near pi.
TEST(Plane, ErrorInvertsRetract) {
  std::mt19937 rng(22);
  const double mags[] = {1e-12, 1e-7, 1e-3, 0.5, 1.5, 2.5, 3.0, M_PI - 1e-4};
  for (double m : mags)
    for (int i = 0; i < 20; ++i) {
      const Plane b = random_plane(rng);
      const Eigen::Vector3d d = test::rotvec(rng, m);
      EXPECT_LT((b.retract(d).error(b) - d).norm(), 1e-9) << "|d| = " << m;
    }
}

TEST(Plane, SignInvariance) {
  std::mt19937 rng(23);
  for (int i = 0; i < 50; ++i) {
    const Plane p = random_plane(rng);
    const Plane neg(Eigen::Vector4d(-p.coeffs()));
    EXPECT_LT(p.error(neg).norm(), 1e-15);
    EXPECT_LT(neg.error(p).norm(), 1e-15);
    // The error to a third plane does not depend on which sign represents p.
    const Plane o = random_plane(rng);
    EXPECT_LT((p.error(o) - neg.error(o)).norm(), 1e-12);
    EXPECT_NEAR(p.signed_distance(Eigen::Vector3d(1, 2, 3)), -neg.signed_distance(Eigen::Vector3d(1, 2, 3)), 1e-15);
  }
}

TEST(Plane, SignedDistance) {
  const Plane p(Eigen::Vector3d(0, 0, 3), -6.0);  // z = 2, normal +z
  EXPECT_NEAR(p.signed_distance(Eigen::Vector3d(1, 1, 5)), 3.0, 1e-15);
  EXPECT_NEAR(p.signed_distance(Eigen::Vector3d(-7, 4, 0)), -2.0, 1e-15);
  const Plane q = Plane::from_point_normal(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 1, 0));
  EXPECT_NEAR(q.signed_distance(Eigen::Vector3d(1, 2, 3)), 0.0, 1e-15);
  EXPECT_NEAR(q.signed_distance(Eigen::Vector3d(2, 3, -9)), std::sqrt(2.0), 1e-14);
  EXPECT_LT(q.oriented_towards(Eigen::Vector3d(-1, 0, 0)).normal().x(), 0.0);
  EXPECT_GT(q.oriented_towards(Eigen::Vector3d(1, 0, 0)).normal().x(), 0.0);
}

// Pop-up SLAM eq. (1): transforming the plane must agree with transforming
// points sampled on it (and signed distances of points off it, as T is rigid).
TEST(Plane, TransformEqualsTransformingPoints) {
  std::mt19937 rng(24);
  for (int i = 0; i < 50; ++i) {
    const Plane plane_a = random_plane(rng);
    const SE3 T_a_b = random_pose(rng, M_PI);
    const Plane plane_b = plane_a.transformed_to(T_a_b);
    // Basis of the plane in frame a.
    const Eigen::Vector3d n = plane_a.normal();
    const Eigen::Vector3d x0 = -plane_a.offset() * n;
    const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
    for (int k = 0; k < 10; ++k) {
      const Eigen::Vector3d c = test::random_vec3(rng, 5.0);
      const Eigen::Vector3d X_a = x0 + c.x() * e1 + c.y() * e2;
      const Eigen::Vector3d X_b = T_a_b.inverse() * X_a;
      EXPECT_NEAR(plane_b.signed_distance(X_b), 0.0, 1e-12);
      const Eigen::Vector3d Y_a = X_a + c.z() * n;
      EXPECT_NEAR(plane_b.signed_distance(T_a_b.inverse() * Y_a), c.z(), 1e-12);
    }
  }
}

TEST(Plane, TransformRoundTrips) {
  std::mt19937 rng(25);
  for (int i = 0; i < 50; ++i) {
    const Plane p = random_plane(rng);
    const SE3 A = random_pose(rng, M_PI), B = random_pose(rng, 2.0);
    EXPECT_LT(p.transformed_to(A).transformed_from(A).error(p).norm(), 1e-12);
    EXPECT_LT(p.transformed_from(A).transformed_to(A).error(p).norm(), 1e-12);
    // Composition: pi_c = (T_a_b T_b_c)^T pi_a = T_b_c^T (T_a_b^T pi_a).
    EXPECT_LT(p.transformed_to(A * B).error(p.transformed_to(A).transformed_to(B)).norm(), 1e-12);
    EXPECT_LT(p.transformed_to(SE3()).error(p).norm(), 1e-15);
  }
}

// Upper bounds on the RANSAC counts: the bound passes, one more is refused naming the option.
TEST(PlaneRansac, CountOptionsHaveUpperBounds) {
  struct Case {
    int RansacPlaneOptions::*field;
    int max;
    const char* name;
  };
  for (const Case& c : {Case{&RansacPlaneOptions::max_planes, 100, "max_planes must be in [1, 100]"},
                        Case{&RansacPlaneOptions::iterations, 100000, "iterations must be in [1, 100000]"},
                        Case{&RansacPlaneOptions::max_score_points, 1000000, "max_score_points must be in [10, 1000000]"}}) {
    RansacPlaneOptions o;
    o.*c.field = c.max;
    EXPECT_NO_THROW(o.check()) << c.name;
    o.*c.field = c.max + 1;
    try {
      o.check();
      ADD_FAILURE() << c.name;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(c.name), std::string::npos) << e.what();
    }
  }
}

}  // namespace popslam
