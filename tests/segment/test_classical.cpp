#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "popslam/segment/classical_segmenter.h"
#include "popslam/segment/ground_segmenter.h"
#include "popslam/segment/segmentation_eval.h"

using namespace popslam;

namespace {
// Camera at height h pitched down by theta (z-up world, floor z = 0).
SE3 pitched_camera(double theta, double h) {
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix3d R;
  R << 1, 0, 0,  //
      0, -s, c,  //
      0, -c, -s;
  return SE3(Eigen::Quaterniond(R), Eigen::Vector3d(0, 0, h));
}
const Camera kCam(500, 500, 320, 240, 640, 480);
}  // namespace

TEST(Horizon, LevelAndPitchedCamera) {
  auto level = floor_horizon_rows(kCam, pitched_camera(0, 1), 640, 480);
  ASSERT_TRUE(level);
  for (double v : *level) EXPECT_NEAR(v, 240.0, 1e-9);  // level: horizon through cy
  const double th = 10 * M_PI / 180;
  auto down = floor_horizon_rows(kCam, pitched_camera(th, 1), 640, 480);
  ASSERT_TRUE(down);
  EXPECT_NEAR((*down)[0], 240 - 500 * std::tan(th), 1e-9);  // v = cy - fy tan(theta)
  EXPECT_NEAR((*down)[639], 240 - 500 * std::tan(th), 1e-9);
  // Half-size image: the camera is scaled.
  auto half = floor_horizon_rows(kCam, pitched_camera(th, 1), 320, 240);
  ASSERT_TRUE(half);
  EXPECT_NEAR((*half)[100], 0.5 * (240 - 500 * std::tan(th)), 1.0);
  // Looking straight down: no horizon row.
  EXPECT_FALSE(floor_horizon_rows(kCam, pitched_camera(M_PI / 2, 1), 640, 480));
}

namespace {
// Light wall above a polyline boundary, darker floor below, both with
// seeded noise: the floor mask is known exactly.
void synthetic_room(cv::Mat& img, cv::Mat& gt) {
  img = cv::Mat(480, 640, CV_8UC3, cv::Scalar(205, 210, 215));
  gt = cv::Mat(480, 640, CV_8UC1, cv::Scalar(0));
  std::vector<cv::Point> floor{{0, 330}, {250, 280}, {640, 300}, {640, 480}, {0, 480}};
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{floor}, cv::Scalar(90, 100, 110));
  cv::fillPoly(gt, std::vector<std::vector<cv::Point>>{floor}, cv::Scalar(255));
  cv::Mat noise(img.size(), CV_8UC3);
  cv::RNG rng(3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 6);
  img += noise;  // saturating; wall 210 +- 6 vs floor 100 +- 6
}
}  // namespace

TEST(Classical, SyntheticRoomWithAndWithoutHorizon) {
  cv::Mat img, gt;
  synthetic_room(img, gt);
  const ClassicalSegmenterOptions opt;
  const ClassicalSegmentation a = segment_floor_classical(img, opt);
  // Boundary within ~1 px on a 640 px wide edge: IoU > 0.98.
  EXPECT_GT(mask_iou(a.mask, gt), 0.98);
  EXPECT_FALSE(a.used_horizon);
  // A level camera puts the horizon at row 240, above the floor: same result.
  const ClassicalSegmentation b = segment_floor_classical(img, opt, kCam, pitched_camera(0, 1));
  EXPECT_TRUE(b.used_horizon);
  EXPECT_GT(mask_iou(b.mask, gt), 0.98);
  // A horizon at row 265 (camera pitched up), just above the boundary's top
  // (280): nothing above it, the floor unchanged.
  const double th = std::atan((240.0 - 265.0) / 500.0);
  const ClassicalSegmentation c = segment_floor_classical(img, opt, kCam, pitched_camera(th, 1));
  ASSERT_TRUE(c.used_horizon);
  EXPECT_EQ(cv::countNonZero(c.mask(cv::Rect(0, 0, 640, 265))), 0);
  EXPECT_GT(mask_iou(c.mask, gt), 0.98);
}

TEST(Classical, BadInput) {
  auto seg = make_ground_segmenter(SegmentOptions{});
  const SegmentationResult e = seg->segment(cv::Mat());
  EXPECT_FALSE(e.ok);
  EXPECT_FALSE(e.warnings.empty());
  const SegmentationResult f = seg->segment(cv::Mat(48, 64, CV_32FC3, cv::Scalar(0)));
  EXPECT_FALSE(f.ok);
  // Uniform image: a valid mask (whatever it is), no crash.
  const SegmentationResult u = seg->segment(cv::Mat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128)));
  EXPECT_TRUE(u.ok);
  EXPECT_EQ(u.mask.size(), cv::Size(640, 480));
  // Tiny and grey images.
  EXPECT_TRUE(seg->segment(cv::Mat(3, 3, CV_8UC1, cv::Scalar(7))).ok);
  EXPECT_TRUE(seg->segment(cv::Mat(120, 160, CV_8UC1, cv::Scalar(7))).ok);
  ClassicalSegmenterOptions bad;
  bad.iterations = 0;
  EXPECT_THROW(bad.check(), Error);
}

// Measured quality on real data (bench_segment --eval prints the full
// figures): corridor samples mean IoU 0.612, TUM fr3/cabinet first 20
// keyframes 0.779 with the GT roll/pitch/height prior. The bounds sit ~0.05
// below, so a regression of the method fails here; they are far from the
// 0.90 target, which the classical backend does not reach (see the report).
TEST(Classical, RealDataIoURegression) {
  auto seg = make_ground_segmenter(SegmentOptions{});
  const auto corridor = load_labelled_samples(POPSLAM_SHARED_DIR "/data/popup_corridor_samples");
  const SegmentationScore c = evaluate_segmentation(*seg, corridor, "corridor");
  EXPECT_EQ(c.n_failed, 0);
  EXPECT_GT(c.mean_iou, 0.56);
  DepthGtOptions dg;
  dg.max_frames = 20;
  const auto tum = load_depth_gt_samples(POPSLAM_SHARED_DIR "/data/tum_fr3_cabinet_keyframes", dg);
  ASSERT_EQ(tum.size(), 20u);
  const SegmentationScore t = evaluate_segmentation(*seg, tum, "tum");
  EXPECT_EQ(t.n_failed, 0);
  EXPECT_GT(t.mean_iou, 0.70);
  for (const auto& f : t.frames) {
    EXPECT_TRUE(std::isfinite(f.iou));
    EXPECT_GE(f.iou, 0.0);
  }
}
