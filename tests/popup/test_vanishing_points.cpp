// Rotation from vanishing points (eq. 5) on synthetic Manhattan frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "popslam/popup/popup.h"
#include "popslam/popup/synthetic_manhattan.h"
#include "popslam/popup/vanishing_points.h"

namespace popslam {
namespace {

const Camera kCam(500, 500, 319.5, 239.5, 640, 480);
constexpr double kDeg = M_PI / 180.0;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(VanishingPoints, ExactLinesGiveTheExactRotation) {
  SyntheticManhattanOptions so;
  so.noise_px = 0;
  so.outlier_fraction = 0;
  so.seed = 3;
  const auto f = make_synthetic_manhattan_frame(kCam, so);
  const auto r = estimate_manhattan_rotation(kCam, f.segments);
  ASSERT_TRUE(r.ok) << r.message;
  // Noise-free lines: only round-off after Gauss-Newton.
  EXPECT_LT(manhattan_rotation_error(r.R_world_cam, f.T_world_cam.rotation()), 1e-6);
  EXPECT_LT(gravity_angle_error(r.R_world_cam, f.T_world_cam.rotation()), 1e-6);
  EXPECT_EQ(r.inliers, static_cast<int>(f.segments.size()));
}

TEST(VanishingPoints, MedianErrorBelowOneDegreeOnNoisyFramesWithOutliers) {
  std::vector<double> grav, full;
  for (std::uint32_t seed = 1; seed <= 30; ++seed) {
    SyntheticManhattanOptions so;
    so.seed = seed;  // 0.5 px noise, 10 % outliers
    const auto f = make_synthetic_manhattan_frame(kCam, so);
    const auto r = estimate_manhattan_rotation(kCam, f.segments);
    ASSERT_TRUE(r.ok) << r.message;
    grav.push_back(gravity_angle_error(r.R_world_cam, f.T_world_cam.rotation()) / kDeg);
    full.push_back(manhattan_rotation_error(r.R_world_cam, f.T_world_cam.rotation()) / kDeg);
  }
  // The target for synthetic frames: <= 1 deg median.
  EXPECT_LT(median(grav), 1.0);
  EXPECT_LT(median(full), 1.0);
  // And roll/pitch through the pose helper agree with the truth.
  SyntheticManhattanOptions so;
  so.seed = 11;
  const auto f = make_synthetic_manhattan_frame(kCam, so);
  const auto r = estimate_manhattan_rotation(kCam, f.segments);
  const auto est = roll_pitch_height(pose_from_vanishing_points(r, 1.0));
  const auto tru = roll_pitch_height(f.T_world_cam);
  EXPECT_NEAR(est.roll, tru.roll, 1.5 * kDeg);
  EXPECT_NEAR(est.pitch, tru.pitch, 1.5 * kDeg);
  EXPECT_EQ(est.height, 1.0);
}

TEST(VanishingPoints, TooFewLinesFailCleanly) {
  const auto r = estimate_manhattan_rotation(kCam, {LineSegment{{0, 0}, {100, 0}}});
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.message.empty());
  EXPECT_FALSE(estimate_manhattan_rotation(kCam, {}).ok);
}

}  // namespace
}  // namespace popslam
