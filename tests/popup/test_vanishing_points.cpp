// Rotation from vanishing points (eq. 5) on synthetic Manhattan frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "popslam/core/error.h"
#include "popslam/io/calibration.h"
#include "popslam/io/image_io.h"
#include "popslam/io/trajectory.h"
#include "popslam/lines/line_detector.h"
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

// A room turned by 37 deg in its dataset's world: per-frame Manhattan
// estimates (each in its own one of the 4 yaw symmetries, 0.5 deg of
// rotation noise) give errors of the noise only once the yaw is fitted; a
// fitted yaw that is off would add to every frame.
TEST(VanishingPoints, FittedManhattanYawLeavesThePerFrameError) {
  const Eigen::Matrix3d R_wm = Eigen::AngleAxisd(37 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<Eigen::Matrix3d> R_mc, R_wc;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Matrix3d R_true = Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                   Eigen::AngleAxisd(-M_PI / 2 - 0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Vector3d axis = Eigen::Vector3d(std::sin(i), std::cos(2.0 * i), 0.5).normalized();
    const Eigen::Matrix3d E = Eigen::AngleAxisd(0.5 * kDeg, axis).toRotationMatrix();
    const Eigen::Matrix3d sym = Eigen::AngleAxisd((i % 4) * M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    R_wc.push_back(R_true);
    R_mc.push_back(sym * R_wm.transpose() * E * R_true);
  }
  const std::vector<double> e = manhattan_rotation_errors_fitted_yaw(R_mc, R_wc);
  ASSERT_EQ(e.size(), 40u);
  // The fitted yaw averages the noise's yaw parts: within ~0.5/sqrt(40) deg.
  for (double x : e) EXPECT_NEAR(x / kDeg, 0.5, 0.15);
  EXPECT_TRUE(manhattan_rotation_errors_fitted_yaw({}, {}).empty());
  EXPECT_THROW(manhattan_rotation_errors_fitted_yaw(R_mc, {}), Error);
}

// TUM cabinet keyframes 47 and 54 look down 46.8 / 45.7 deg (GT): the up
// axis and the forward horizontal axis are then both about 45 deg from the
// image's -y, and without a hint the forward one is taken as the vertical.
// With the expected up as a hint (the GT up, or one 10 deg off it as a
// tracker's prediction might be) the vertical is the right axis again.
TEST(VanishingPoints, UpHintResolvesTheVerticalOfACameraLookingDown45Degrees) {
  const std::string dir = POPSLAM_SHARED_DIR "/data/tum_fr3_cabinet_keyframes";
  const Camera cam = load_camera("tum-fr3");
  const Trajectory gt = read_trajectory(dir + "/truth_cam_poses.txt");
  ASSERT_EQ(gt.size(), 58u);
  for (const int k : {47, 54}) {
    SCOPED_TRACE(k);
    char name[64];
    std::snprintf(name, sizeof name, "/raw_imgs/%04d_rgb_raw.jpg", k);
    const LineSegments lines = detect_lines(load_gray(dir + name));
    const Eigen::Matrix3d R_gt = gt[k].T_world_cam.rotation();
    const Eigen::Vector3d up_gt = R_gt.transpose() * Eigen::Vector3d::UnitZ();
    const auto plain = estimate_manhattan_rotation(cam, lines);
    ASSERT_TRUE(plain.ok) << plain.message;
    EXPECT_GT(gravity_angle_error(plain.R_world_cam, R_gt) / kDeg, 45.0);  // up and forward swapped
    // A tilted hint: up_gt turned 10 deg about the camera x axis.
    const Eigen::Vector3d up_off = Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitX()) * up_gt;
    for (const Eigen::Vector3d& hint : {up_gt, up_off}) {
      const auto r = estimate_manhattan_rotation(cam, lines, {}, hint);
      ASSERT_TRUE(r.ok) << r.message;
      // The single-image VP error on cabinet (popup-eval median 0.83 deg)
      // plus the 0.65 deg between the dataset's z axis and the floor.
      EXPECT_LT(gravity_angle_error(r.R_world_cam, R_gt) / kDeg, 3.0);
    }
  }
  EXPECT_THROW(estimate_manhattan_rotation(kCam, {}, {}, Eigen::Vector3d::Zero()), Error);
}

TEST(VanishingPoints, TooFewLinesFailCleanly) {
  const auto r = estimate_manhattan_rotation(kCam, {LineSegment{{0, 0}, {100, 0}}});
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.message.empty());
  EXPECT_FALSE(estimate_manhattan_rotation(kCam, {}).ok);
}

}  // namespace
}  // namespace popslam
