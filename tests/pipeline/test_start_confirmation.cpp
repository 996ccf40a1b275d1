// The start's gravity judged by the first keyframes (pipeline/start_confirmation.h):
// samples whose rotations and vanishing-point ups are made from a known
// world, so the consensus and the start's error are known exactly.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "popslam/pipeline/start_confirmation.h"

namespace popslam {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix3d rot(double deg, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(deg * kDeg, axis.normalized()).toRotationMatrix();
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

// Keyframes looking around a room (yaw steps, a downward pitch) whose
// estimated rotations are the true ones tilted by `start_tilt`: the start's
// gravity error carried along by the rotations between keyframes. Each
// keyframe's own up is the true up in its camera, turned by `noise_deg`
// about a random axis across it.
std::vector<GravitySample> samples(int n, const Eigen::Matrix3d& start_tilt, double noise_deg, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::vector<GravitySample> out;
  for (int k = 0; k < n; ++k) {
    const Eigen::Matrix3d R_true = rot(20.0 * k, Eigen::Vector3d::UnitZ()) * rot(-100, Eigen::Vector3d::UnitX());
    GravitySample s;
    s.keyframe = k;
    s.R_world_cam = start_tilt * R_true;
    Eigen::Vector3d up = R_true.transpose() * Eigen::Vector3d::UnitZ();
    if (noise_deg > 0) {
      const Eigen::Vector3d a = up.unitOrthogonal(), b = up.cross(a);
      const Eigen::Vector3d axis = g(rng) * a + g(rng) * b;
      up = rot(noise_deg * axis.norm() / std::sqrt(2.0), axis) * up;
    }
    s.up_cam = up;
    s.segments = 20;
    out.push_back(s);
  }
  return out;
}

TEST(StartConfirmation, ConsensusMeasuresTheStartsTilt) {
  StartOptions opt;
  // The start 7 deg off about the world x: every keyframe carried by exact
  // rotations sees its true up 7 deg from the world z.
  const Eigen::Matrix3d tilt = rot(7, Eigen::Vector3d::UnitX());
  const std::vector<GravitySample> s = samples(6, tilt, 0, 1);
  const StartConfirmation c = confirm_start(s, opt);
  ASSERT_TRUE(c.decided) << c.message;
  EXPECT_FALSE(c.confirmed);
  EXPECT_NEAR(c.correction_deg, 7.0, 1e-9);
  EXPECT_NEAR(c.sigma_deg, 0.0, 1e-9);
  EXPECT_EQ(c.samples, 6);
  EXPECT_EQ(c.outliers, 0);
  // In the first camera the consensus is the true up: starting from it
  // removes the tilt.
  const Eigen::Vector3d up_true = (tilt.transpose() * s.front().R_world_cam).transpose() * Eigen::Vector3d::UnitZ();
  EXPECT_LT(angle_deg(c.up_start_cam, up_true), 1e-9);
}

TEST(StartConfirmation, AgreeingStartIsConfirmed) {
  StartOptions opt;
  StartConfirmation c = confirm_start(samples(6, rot(4, Eigen::Vector3d::UnitY()), 0, 1), opt);
  ASSERT_TRUE(c.decided);
  EXPECT_TRUE(c.confirmed);  // 4 deg < start.restart_deg = 5
  EXPECT_NEAR(c.correction_deg, 4.0, 1e-9);
  // A larger correction within 3 standard errors of a noisy consensus is
  // not trusted either: four samples 9 deg around a point 6 deg from z.
  opt.confirm_gate_deg = 30;
  std::vector<GravitySample> noisy(4);
  const double off[4][2] = {{15, 0}, {-3, 0}, {6, 9}, {6, -9}};
  for (int i = 0; i < 4; ++i) {
    noisy[static_cast<std::size_t>(i)].keyframe = i;
    noisy[static_cast<std::size_t>(i)].up_cam = rot(off[i][1], Eigen::Vector3d::UnitX()) *
                                                rot(off[i][0], Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ();
  }
  c = confirm_start(noisy, opt);
  ASSERT_TRUE(c.decided) << c.message;
  EXPECT_GT(c.correction_deg, opt.restart_deg);
  EXPECT_LT(c.correction_deg, 3 * c.sigma_deg);
  EXPECT_TRUE(c.confirmed);
}

TEST(StartConfirmation, WrongAxisKeyframeIsAnOutlier) {
  StartOptions opt;
  std::vector<GravitySample> s = samples(6, rot(2, Eigen::Vector3d::UnitY()), 0, 1);
  // One keyframe's vanishing points took a horizontal axis for the vertical.
  s[3].up_cam = rot(90, Eigen::Vector3d::UnitX()) * s[3].up_cam;
  const StartConfirmation c = confirm_start(s, opt);
  ASSERT_TRUE(c.decided);
  EXPECT_EQ(c.outliers, 1);
  EXPECT_NEAR(c.correction_deg, 2.0, 1e-9);
}

TEST(StartConfirmation, StandardErrorFollowsTheSamplesNoise) {
  StartOptions opt;
  opt.confirm_gate_deg = 10;  // keep every sample of a 1-deg noise
  // 1 deg noise per keyframe: the mean of n has a standard error of
  // 1 / sqrt(n) deg; the estimate from one draw of n = 20 is within 50 % of
  // it (its relative spread is about 1 / sqrt(2 (n - 1)) = 16 %: 3 sigma).
  const int n = 20;
  const StartConfirmation c = confirm_start(samples(n, Eigen::Matrix3d::Identity(), 1.0, 7), opt);
  ASSERT_TRUE(c.decided);
  EXPECT_EQ(c.outliers, 0);
  const double expected = 1.0 / std::sqrt(n);
  EXPECT_GT(c.sigma_deg, 0.5 * expected);
  EXPECT_LT(c.sigma_deg, 1.5 * expected);
  // And the consensus itself is within 3 standard errors of the truth.
  EXPECT_LT(c.correction_deg, 3 * expected);
}

TEST(StartConfirmation, TooFewOrDisagreeingSamplesDecideNothing) {
  StartOptions opt;
  StartConfirmation c = confirm_start(samples(2, Eigen::Matrix3d::Identity(), 0, 1), opt);
  EXPECT_FALSE(c.decided);
  EXPECT_NE(c.message.find("3 needed"), std::string::npos) << c.message;
  // Four keyframes, each 20 deg from the others: no three agree within 5 deg.
  std::vector<GravitySample> s = samples(4, Eigen::Matrix3d::Identity(), 0, 1);
  for (std::size_t k = 1; k < s.size(); ++k)
    s[k].up_cam = rot(20.0 * static_cast<double>(k), Eigen::Vector3d::UnitX()) * s[k].up_cam;
  c = confirm_start(s, opt);
  EXPECT_FALSE(c.decided);
  EXPECT_NE(c.message.find("agree"), std::string::npos) << c.message;
}

}  // namespace
}  // namespace popslam

#include <spdlog/spdlog.h>

#include "../small_scene.h"
#include "popslam/pipeline/slam_system.h"

namespace popslam {
namespace {

// A start 8 deg off gravity (a wrong vanishing point) on rendered frames:
// the first keyframes' own vanishing points, carried by the direct
// tracking's rotations, see the error; the same frames started again from
// their consensus are within 2.5 deg of the truth and confirmed.
// Measured: consensus 9.4 deg from the start, the re-run's start 1.4 deg
// from the truth (15 deg: 1.6; from 20 deg the direct tracking on so wrong
// a depth no longer gives the rotations), and the re-run's own check 4.8
// deg from it: the consensus errs by several degrees (the first tracked
// keyframe's rotation), hence start.restart_deg = 5.
TEST(StartConfirmation, RenderedRoomCatchesAWrongStart) {
  if (std::getenv("DEBUG_START")) spdlog::set_level(spdlog::level::debug);
  const synth::SynthSequence seq = test::small_scene("room", 120);
  SlamOptions opt;
  opt.odometry.source = OdometrySource::kDirect;
  const Eigen::Vector3d up_gt = seq.frames[0].T_world_cam.rotation().transpose() * Eigen::Vector3d::UnitZ();
  const auto run = [&](const Eigen::Vector3d& up_start) {
    SlamSystem slam(seq.camera, opt);
    slam.set_start_up(up_start);
    for (std::size_t i = 0; i < seq.frames.size() && !(slam.start_confirmation() && slam.start_confirmation()->decided);
         ++i) {
      const auto& f = seq.frames[i];
      slam.add_frame(FrameInput{f.timestamp, std::to_string(i), f.rgb, {}, f.T_world_cam, {}});
    }
    EXPECT_TRUE(slam.start_confirmation());
    return slam.start_confirmation().value_or(StartConfirmation{});
  };
  const StartConfirmation c = run(rot(8, up_gt.unitOrthogonal()) * up_gt);
  ASSERT_TRUE(c.decided) << c.message;
  EXPECT_FALSE(c.confirmed) << c.message;
  EXPECT_GT(c.correction_deg, 5.0) << c.message;
  EXPECT_LT(angle_deg(c.up_start_cam, up_gt), 2.5) << c.message;
  const StartConfirmation again = run(c.up_start_cam);
  ASSERT_TRUE(again.decided) << again.message;
  EXPECT_TRUE(again.confirmed) << again.message;
}

}  // namespace
}  // namespace popslam
