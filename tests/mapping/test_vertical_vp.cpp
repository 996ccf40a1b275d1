#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "popslam/mapping/vertical_vp.h"

using namespace popslam;

namespace {
// Images of vertical 3D segments seen by a camera at T_world_cam.
LineSegments vertical_lines(const Camera& cam, const SE3& T_wc, int n, double noise_px, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-3, 3), uy(2, 6);
  std::normal_distribution<double> nz(0, noise_px);
  const SE3 T_cw = T_wc.inverse();
  LineSegments out;
  while (static_cast<int>(out.size()) < n) {
    const Eigen::Vector3d base(ux(rng), uy(rng) + T_wc.translation().y(), 0.2);
    const auto p0 = cam.project(T_cw * base), p1 = cam.project(T_cw * Eigen::Vector3d(base + Eigen::Vector3d(0, 0, 1.5)));
    if (!p0 || !p1 || !cam.in_image(*p0) || !cam.in_image(*p1)) continue;
    out.push_back({*p0 + Eigen::Vector2d(nz(rng), nz(rng)), *p1 + Eigen::Vector2d(nz(rng), nz(rng))});
  }
  // Clutter: horizontal-ish segments must not disturb the estimate.
  out.push_back({{10, 400}, {300, 420}});
  out.push_back({{320, 100}, {600, 90}});
  return out;
}
}  // namespace

TEST(VerticalVp, RecoversRollAndPitch) {
  const Camera cam(535.4, 539.2, 320.1, 247.6, 640, 480);
  // Pitched down 15 deg and rolled 5 deg.
  const Eigen::Matrix3d R_level = pose_from_up(Eigen::Vector3d(0, -1, 0), 1.0).rotation();
  const Eigen::Matrix3d R = R_level * Eigen::AngleAxisd(-15 * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                            Eigen::AngleAxisd(5 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const SE3 T_wc(R, Eigen::Vector3d(0, 0, 1.2));
  const Eigen::Vector3d up_true = R.transpose() * Eigen::Vector3d::UnitZ();
  const auto r = estimate_up_direction(vertical_lines(cam, T_wc, 12, 0.5, 3), cam);
  ASSERT_TRUE(r.has_value());
  // 0.5 px endpoint noise on ~1.5 m segments at 2-6 m (>= 100 px long) moves
  // each interpretation plane by < 0.5 deg; 12 segments average it down.
  EXPECT_LT(std::acos(std::min(1.0, r->up_cam.dot(up_true))) * 180 / M_PI, 0.5);
  EXPECT_EQ(r->inliers, 12);
  // The pose built from it has the same roll/pitch (up vector) and height.
  const SE3 T = pose_from_up(r->up_cam, 1.2);
  EXPECT_NEAR((T.rotation().transpose() * Eigen::Vector3d::UnitZ() - r->up_cam).norm(), 0, 1e-12);
  EXPECT_NEAR(T.translation().z(), 1.2, 1e-12);
}

TEST(VerticalVp, LevelCameraPoseMatchesConvention) {
  // docs: a level camera at 1 m is R_wc = [[1,0,0],[0,0,1],[0,-1,0]].
  const SE3 T = pose_from_up(Eigen::Vector3d(0, -1, 0), 1.0);
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  EXPECT_NEAR((T.rotation() - R).norm(), 0, 1e-12);
}

TEST(VerticalVp, NotEnoughLinesGivesNothing) {
  const Camera cam(535.4, 539.2, 320.1, 247.6, 640, 480);
  EXPECT_FALSE(estimate_up_direction({}, cam).has_value());
  EXPECT_FALSE(estimate_up_direction({{{10, 10}, {300, 12}}}, cam).has_value());
}
