#include <gtest/gtest.h>

#include <random>

#include "popslam/geometry/plane.h"
#include "popslam/geometry/se3.h"

namespace popslam {

TEST(SE3, ExpLogRoundTrip) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int i = 0; i < 200; ++i) {
    Eigen::Matrix<double, 6, 1> xi;
    for (int k = 0; k < 6; ++k) xi(k) = u(rng);
    if (xi.tail<3>().norm() > 3.1) continue;
    const SE3 T = SE3::exp(xi);
    EXPECT_LT((T.log() - xi).norm(), 1e-9);
  }
}

TEST(Plane, TransformRoundTrip) {
  const SE3 T(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())),
              Eigen::Vector3d(1, -2, 0.5));
  const Plane pw(Eigen::Vector3d(0, 0, 1), 0.0);
  const Plane pc = pw.transformed_to(T);
  EXPECT_LT(pc.transformed_from(T).error(pw).norm(), 1e-12);
}

}  // namespace popslam
