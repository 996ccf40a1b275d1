// SE3/Sim3 with ceres::Jet scalars: they compile, and automatic derivatives
// stay finite and agree with the analytic ones in every exp/log branch
// (zero rotation, where a careless sqrt(|w|^2) would give NaN derivatives).
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <random>

#include "popslam/geometry/point_jacobians.h"
#include "popslam/geometry/sim3.h"
#include "test_util.h"

namespace popslam {

using Jet7 = ceres::Jet<double, 7>;
using Vec7 = Eigen::Matrix<double, 7, 1>;

Eigen::Matrix<Jet7, 7, 1> seed(const Vec7& x) {
  Eigen::Matrix<Jet7, 7, 1> j;
  for (int k = 0; k < 7; ++k) j(k) = Jet7(x(k), k);
  return j;
}

// d log(exp(xi)) / d xi = I wherever log is the inverse of exp (|omega| < pi).
TEST(Jets, Sim3LogExpDerivativeIsIdentity) {
  std::mt19937 rng(51);
  const double angles[] = {0.0, 1e-9, 1e-3, 0.7, 2.0, 3.0};
  const double sigmas[] = {0.0, 1e-9, 0.5, -1.5, 2.0};
  for (double angle : angles)
    for (double sigma : sigmas) {
      Vec7 xi;
      xi << test::random_vec3(rng, 3.0), test::rotvec(rng, angle), sigma;
      const Eigen::Matrix<Jet7, 7, 1> out = Sim3T<Jet7>::exp(seed(xi)).log();
      for (int r = 0; r < 7; ++r) {
        EXPECT_NEAR(out(r).a, xi(r), 1e-10);
        for (int c = 0; c < 7; ++c) {
          ASSERT_TRUE(std::isfinite(out(r).v(c))) << "angle " << angle << " sigma " << sigma;
          // 1e-7: near |omega| = 3 the derivative of W^-1 is ill-conditioned.
          EXPECT_NEAR(out(r).v(c), r == c ? 1.0 : 0.0, 1e-7) << "angle " << angle << " sigma " << sigma << " (" << r
                                                              << "," << c << ")";
        }
      }
    }
}

TEST(Jets, Sim3PointDerivativeMatchesAnalytic) {
  std::mt19937 rng(52);
  for (double angle : {0.0, 0.4, 2.9}) {
    Vec7 x;
    x << test::random_vec3(rng, 2.0), test::rotvec(rng, angle), -0.3;
    const Sim3 S = Sim3::exp(x);
    const Eigen::Vector3d p = test::random_vec3(rng, 4.0);
    const Eigen::Matrix<Jet7, 3, 1> y =
        S.cast<Jet7>() * (Sim3T<Jet7>::exp(seed(Vec7::Zero())) * p.cast<Jet7>());
    const Eigen::Matrix<double, 3, 7> J = d_transform_point_d_xi(S, p);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 7; ++c) EXPECT_NEAR(y(r).v(c), J(r, c), 1e-12);
  }
}

TEST(Jets, SE3PointDerivativeMatchesAnalytic) {
  using Jet6 = ceres::Jet<double, 6>;
  std::mt19937 rng(53);
  const SE3 T = SE3::exp((Eigen::Matrix<double, 6, 1>() << test::random_vec3(rng, 2.0), test::rotvec(rng, 1.0)).finished());
  const Eigen::Vector3d p = test::random_vec3(rng, 4.0);
  Eigen::Matrix<Jet6, 6, 1> xi;
  for (int k = 0; k < 6; ++k) xi(k) = Jet6(0.0, k);
  const Eigen::Matrix<Jet6, 3, 1> y = T.cast<Jet6>() * (SE3T<Jet6>::exp(xi) * p.cast<Jet6>());
  const Eigen::Matrix<double, 3, 6> J = d_transform_point_d_xi(T, p);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 6; ++c) EXPECT_NEAR(y(r).v(c), J(r, c), 1e-12);
}

}  // namespace popslam
