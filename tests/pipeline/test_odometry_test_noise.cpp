// odometry.test_noise (for tests and evaluation): off is the identity, the
// noise depends on the seed and keyframe only, and its size is the option's.
#include <gtest/gtest.h>

#include <cmath>

#include "popslam/geometry/so3.h"
#include "popslam/pipeline/odometry_test_noise.h"

namespace popslam {
namespace {

const SE3 kStep(Eigen::Matrix3d(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY())), Eigen::Vector3d(0.1, 0, 0.2));

TEST(OdometryTestNoise, OffIsTheIdentity) {
  const SE3 T = with_test_noise(kStep, OdometryTestNoise{}, 7, 0);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(T.data()[i], kStep.data()[i]);
}

TEST(OdometryTestNoise, DependsOnSeedKeyframeAndMeasurementOnly) {
  OdometryTestNoise o;
  o.translation_m = 0.05;
  o.rotation_deg = 0.5;
  o.seed = 3;
  const SE3 a = with_test_noise(kStep, o, 10, 0), b = with_test_noise(kStep, o, 10, 0);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(a.data()[i], b.data()[i]);
  EXPECT_GT((with_test_noise(kStep, o, 11, 0).translation() - a.translation()).norm(), 0);
  EXPECT_GT((with_test_noise(kStep, o, 10, 1).translation() - a.translation()).norm(), 0);
  o.seed = 4;
  EXPECT_GT((with_test_noise(kStep, o, 10, 0).translation() - a.translation()).norm(), 0);
}

TEST(OdometryTestNoise, StdIsTheOptions) {
  OdometryTestNoise o;
  o.translation_m = 0.1;
  o.rotation_deg = 2.0;
  const int n = 4000;
  double st = 0, sr = 0;
  for (int k = 0; k < n; ++k) {
    const SE3 D = kStep.inverse() * with_test_noise(kStep, o, k, 0);
    st += D.translation().squaredNorm();
    sr += std::pow(so3_log<double>(D.quaternion()).norm(), 2);
  }
  // 3 axes: E|t|^2 = 3 sigma^2. The estimate's relative std over n draws of a
  // chi-square with 3 dof is sqrt(2 / (3 n)) = 1.3 %; 5 % is ~4 of them.
  EXPECT_NEAR(std::sqrt(st / (3 * n)), 0.1, 0.005);
  EXPECT_NEAR(std::sqrt(sr / (3 * n)) * 180 / M_PI, 2.0, 0.1);
}

}  // namespace
}  // namespace popslam
