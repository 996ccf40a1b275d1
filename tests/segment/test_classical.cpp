#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "popslam/eval/segmentation_eval.h"
#include "popslam/segment/ceiling_segmentation.h"
#include "popslam/segment/classical_segmenter.h"
#include "popslam/segment/ground_segmenter.h"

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

// The upside-down image's hints: their horizon is the original's, turned
// upside down (rows v -> 479 - v), for level, pitched and rolled cameras.
TEST(Horizon, MirroredHintsTurnItUpsideDown) {
  for (const auto& [pitch, roll] : {std::pair{0.0, 0.0}, {0.2, 0.0}, {-0.1, 0.05}, {0.15, -0.1}}) {
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const SE3 T(pitched_camera(pitch, 1.3).rotation() * Rz, Eigen::Vector3d(0.4, -1, 1.3));
    SegmentationHints h;
    h.camera = kCam;
    h.T_world_cam = T;
    const SegmentationHints m = mirrored_hints(h);
    ASSERT_TRUE(m.camera && m.T_world_cam);
    EXPECT_NEAR(m.T_world_cam->rotation().determinant(), 1.0, 1e-12);
    const auto a = floor_horizon_rows(kCam, T, 640, 480), b = floor_horizon_rows(*m.camera, *m.T_world_cam, 640, 480);
    ASSERT_TRUE(a && b);
    for (int u : {0, 200, 639}) EXPECT_NEAR((*b)[u], 479.0 - (*a)[u], 1e-9) << pitch << " " << roll;
  }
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

// Floor seen again above an occluder: wall above row 200, floor below, a
// differently coloured box standing on the floor (rows 260..400) hides the
// floor in its columns, which reappears behind it (rows 200..260). The one-run
// DP cannot hold that strip; the extra-blob step must add it.
TEST(Classical, FloorBehindOccluderIsAdded) {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(205, 210, 215)), gt(480, 640, CV_8UC1, cv::Scalar(0));
  img(cv::Rect(0, 200, 640, 280)).setTo(cv::Scalar(90, 100, 110));
  gt(cv::Rect(0, 200, 640, 280)).setTo(255);
  img(cv::Rect(220, 260, 200, 140)).setTo(cv::Scalar(40, 60, 150));
  gt(cv::Rect(220, 260, 200, 140)).setTo(0);
  cv::Mat noise(img.size(), CV_8UC3);
  cv::RNG rng(5);
  rng.fill(noise, cv::RNG::NORMAL, 0, 6);
  img += noise;
  const cv::Rect behind(236, 208, 168, 44);  // the hidden strip minus a margin of a few work pixels
  // Blobs are only added below a known horizon: camera pitched so that it
  // lies at row 150, above the strip (the wall above it is the "other" seed).
  const SE3 T = pitched_camera(std::atan((240.0 - 150.0) / 500.0), 1.0);
  ClassicalSegmenterOptions opt;
  const ClassicalSegmentation with = segment_floor_classical(img, opt, kCam, T);
  ASSERT_TRUE(with.used_horizon);
  EXPECT_GT(cv::countNonZero(with.mask(behind)), 0.95 * behind.area());
  // Remaining errors are the blob's coarse (4 px) outline: IoU > 0.97.
  EXPECT_GT(mask_iou(with.mask, gt), 0.97);
  opt.extra_min_area = 0;
  const ClassicalSegmentation without = segment_floor_classical(img, opt, kCam, T);
  EXPECT_LT(cv::countNonZero(without.mask(behind)), 0.05 * behind.area());
  // Without a horizon the step is off (floor-coloured walls would join).
  opt.extra_min_area = ClassicalSegmenterOptions{}.extra_min_area;
  EXPECT_LT(cv::countNonZero(segment_floor_classical(img, opt).mask(behind)), 0.05 * behind.area());
}

// Without a horizon the top rows seed the non-floor colours; the floor may
// not claim them either. A floor-coloured door frame running up the left
// 60 columns otherwise joins the floor run up to row 0 (corridor sample
// rgb_0115: IoU 0.39 -> 0.45).
TEST(Classical, FloorStaysOutOfTheTopRowsWithoutAHorizon) {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(205, 210, 215));
  img(cv::Rect(0, 200, 640, 280)).setTo(cv::Scalar(90, 100, 110));
  img(cv::Rect(0, 0, 60, 200)).setTo(cv::Scalar(90, 100, 110));
  cv::Mat noise(img.size(), CV_8UC3);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::NORMAL, 0, 4);
  img += noise;
  ClassicalSegmenterOptions opt;
  const cv::Rect top(0, 0, 640, static_cast<int>(opt.other_top_fraction * 480));
  const ClassicalSegmentation with = segment_floor_classical(img, opt);
  ASSERT_FALSE(with.used_horizon);
  EXPECT_EQ(cv::countNonZero(with.mask(top)), 0);
  // The floor below is untouched: all of rows 204..480.
  EXPECT_GT(cv::countNonZero(with.mask(cv::Rect(0, 204, 640, 276))), 0.99 * 640 * 276);
  opt.cap_top_without_horizon = false;
  EXPECT_GT(cv::countNonZero(segment_floor_classical(img, opt).mask(top)), 0.5 * 60 * top.height);
}

// A box standing on the floor with a contact shadow at its base: the floor
// darkens over the 40 rows below the box to half its lightness (same
// chroma). The colour model calls the dark rows "other", so the run stops
// at a weak step inside the shadow; the climb carries it through the
// smooth shadow to the box's bottom edge (row 400), the ground-wall edge.
TEST(Classical, ContactShadowClimbsToTheObjectsBase) {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(205, 210, 215));
  img(cv::Rect(0, 200, 640, 280)).setTo(cv::Scalar(140, 145, 150));
  img(cv::Rect(220, 260, 200, 140)).setTo(cv::Scalar(40, 60, 150));
  for (int y = 400; y < 440; ++y) {
    const double f = 0.5 + 0.4 * (y - 400) / 40.0;
    img(cv::Rect(200, y, 240, 1)).setTo(cv::Scalar(140 * f, 145 * f, 150 * f));
  }
  cv::Mat noise(img.size(), CV_8UC3);
  cv::RNG rng(5);
  rng.fill(noise, cv::RNG::NORMAL, 0, 4);
  img += noise;
  const cv::Rect strip(240, 404, 160, 36);
  ClassicalSegmenterOptions opt;
  const ClassicalSegmentation with = segment_floor_classical(img, opt);
  // Edge snapping at full resolution: the boundary on the box's edge to a
  // pixel or two, the whole strip floor.
  EXPECT_NEAR(with.boundary[320], 400.0, 2.0);
  EXPECT_GT(cv::countNonZero(with.mask(strip)), 0.98 * strip.area());
  opt.climb_max_rows = 0;
  const ClassicalSegmentation without = segment_floor_classical(img, opt);
  // Measured: the run ends 24 rows below the box, 55 % of the strip floor.
  EXPECT_GT(without.boundary[320], 410.0);
  EXPECT_LT(cv::countNonZero(without.mask(strip)), 0.8 * strip.area());
  // The run ends 6 work rows (of 120) below the box: a climb limited to 2
  // rows, which cannot reach the box's step, leaves it there.
  opt.climb_max_rows = 2;
  EXPECT_GT(segment_floor_classical(img, opt).boundary[320], 410.0);
}

// The same on TUM fr3/cabinet keyframe 18 (GT pose hint): the floor just in
// front of the cabinet is shaded, the run stopped ~40 px short of its base
// and no wall was popped. With the climb the boundary in the cabinet's
// columns (x 280..400) is its bottom edge, rows ~312..336 (measured median
// 325 with, 366 without); the frame's floor IoU rises 0.963 -> 0.987.
TEST(Classical, CabinetBaseIsTheBoundaryOnRealData) {
  const auto tum = load_depth_gt_samples(POPSLAM_SHARED_DIR "/data/tum_fr3_cabinet_keyframes");
  ASSERT_EQ(tum.size(), 58u);
  const SegmentationSample& s = tum[18];
  ASSERT_TRUE(s.hints.camera && s.hints.T_world_cam);
  const auto median_boundary = [&](const ClassicalSegmenterOptions& opt, double* iou) {
    const ClassicalSegmentation r = segment_floor_classical(s.bgr, opt, s.hints.camera, s.hints.T_world_cam);
    *iou = mask_iou(r.mask, s.gt, s.valid);
    std::vector<double> b(r.boundary.begin() + 280, r.boundary.begin() + 400);
    std::nth_element(b.begin(), b.begin() + 60, b.end());
    return b[60];
  };
  ClassicalSegmenterOptions opt;
  double iou_with = 0, iou_without = 0;
  EXPECT_LT(median_boundary(opt, &iou_with), 335.0);
  opt.climb_max_rows = 0;
  EXPECT_GT(median_boundary(opt, &iou_without), 355.0);
  EXPECT_GT(iou_with, iou_without + 0.01);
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
// figures). The method is deterministic; each bound is the measured mean
// minus two standard errors of the per-frame IoU (sd / sqrt(N)), i.e. how far
// the mean may move for an equally good method on another N frames, so a real
// regression fails while a harmless change of a few frames does not:
//   TUM fr3/cabinet, 58 keyframes, GT pose prior: 0.915, sd 0.046, SE 0.006 -> 0.90
//   ICL kt3, 100 frames, GT pose prior:           0.163, sd 0.084, SE 0.008 -> 0.14
// (GT floor re-fitted per frame, DepthGtOptions::refine_per_frame, without
// the band of wall at each foot, trim_feet: against the GT with the band
// the means were 0.917 and 0.186, the bounds 0.90 and 0.17.) The
// corridor set has 4 frames (SE 0.11), too few for that rule: its bounds sit
// 0.05 below the measured 0.643 (0.662 with a level camera 1 m up, the set's
// documented setup) as plain regression guards. Only TUM reaches the 0.90
// target (see classical_segmenter.h for the failure modes).
TEST(Classical, RealDataIoURegression) {
  auto seg = make_ground_segmenter(SegmentOptions{});
  const std::string corridor_dir = POPSLAM_SHARED_DIR "/data/popup_corridor_samples";
  const SegmentationScore c = evaluate_segmentation(*seg, load_labelled_samples(corridor_dir), "corridor");
  EXPECT_EQ(c.n_failed, 0);
  EXPECT_GT(c.mean_iou, 0.59);  // 0.604 without cap_top_without_horizon
  {
    // Level camera 1 m up with the intrinsics of data/README.md.
    auto s = load_labelled_samples(corridor_dir);
    for (auto& smp : s) {
      smp.hints.camera = smp.bgr.rows == 512 ? Camera(371.975, 372.164, 315.632, 250.593, 640, 512)
                                             : Camera(570.3422, 570.3422, 319.5, 239.5, 640, 480);
      smp.hints.T_world_cam = pitched_camera(0, 1.0);
    }
    const SegmentationScore l = evaluate_segmentation(*seg, s, "corridor_level");
    EXPECT_GT(l.mean_iou, 0.61);
  }
  const auto tum = load_depth_gt_samples(POPSLAM_SHARED_DIR "/data/tum_fr3_cabinet_keyframes");
  ASSERT_EQ(tum.size(), 58u);
  const SegmentationScore t = evaluate_segmentation(*seg, tum, "tum");
  EXPECT_EQ(t.n_failed, 0);
  EXPECT_GT(t.mean_iou, 0.90);  // 0.911 without the contact-strip climb (CabinetBaseIsTheBoundaryOnRealData checks it)
  for (const auto& f : t.frames) {
    EXPECT_TRUE(std::isfinite(f.iou));
    EXPECT_GE(f.iou, 0.0);
  }
  const auto icl = load_depth_gt_samples(POPSLAM_SHARED_DIR "/data/icl_office_kt3");
  ASSERT_EQ(icl.size(), 100u);
  const SegmentationScore i = evaluate_segmentation(*seg, icl, "icl");
  EXPECT_EQ(i.n_failed, 0);
  EXPECT_GT(i.mean_iou, 0.14);
}

namespace {
// A floor and a wall of the same colour, two horizontal edges (a baseboard's
// top and bottom, say) at rows 60 and 90: colour cannot tell which edge is the
// boundary; a floor prior can, and the DP still puts it on an edge.
cv::Mat two_edge_image() {
  cv::Mat img(120, 160, CV_8UC3, cv::Scalar(150, 150, 150));
  cv::rectangle(img, {0, 60}, {159, 89}, cv::Scalar(120, 120, 120), cv::FILLED);
  return img;
}
cv::Mat prior_below(int row, float below, float above) {
  cv::Mat p(120, 160, CV_32F, cv::Scalar(above));
  p.rowRange(row, 120).setTo(below);
  return p;
}
double median_boundary(const ClassicalSegmentation& s) {
  std::vector<double> b = s.boundary;
  std::nth_element(b.begin(), b.begin() + b.size() / 2, b.end());
  return b[b.size() / 2];
}
}  // namespace

TEST(Classical, FloorPriorPicksTheEdgeAndTheDpKeepsItOnTheEdge) {
  ClassicalSegmenterOptions opt;
  const cv::Mat img = two_edge_image();
  // Prior transitions 4 px off each edge: the boundary must still land on
  // the edge (within the 1-2 px a Sobel step spans at work resolution).
  for (const auto& [prior_row, edge] : {std::pair{64, 60}, std::pair{86, 90}}) {
    FloorPrior prior{prior_below(prior_row, 0.95f, 0.05f), 1.0, true, 0.8};
    const ClassicalSegmentation s = segment_floor_classical(img, opt, std::nullopt, std::nullopt, {}, &prior);
    EXPECT_NEAR(median_boundary(s), edge, 2.0) << "prior from row " << prior_row;
  }
  // Weight 0 and image seeds: the prior has no say, the result is the plain one.
  FloorPrior off{prior_below(64, 0.95f, 0.05f), 0.0, false, 0.8};
  const cv::Mat plain = segment_floor_classical(img, opt).mask;
  EXPECT_EQ(cv::countNonZero(segment_floor_classical(img, opt, std::nullopt, std::nullopt, {}, &off).mask != plain), 0);
}

TEST(Classical, FloorPriorOfTheWrongSizeOrWeightIsRefused) {
  ClassicalSegmenterOptions opt;
  const cv::Mat img = two_edge_image();
  FloorPrior small{cv::Mat(60, 80, CV_32F, cv::Scalar(0.5f)), 1.0, true, 0.8};
  EXPECT_THROW(segment_floor_classical(img, opt, std::nullopt, std::nullopt, {}, &small), Error);
  FloorPrior bad{prior_below(64, 0.9f, 0.1f), -1.0, true, 0.8};
  EXPECT_THROW(segment_floor_classical(img, opt, std::nullopt, std::nullopt, {}, &bad), Error);
  bad.weight = 1.0, bad.seed_probability = 0.4;
  EXPECT_THROW(segment_floor_classical(img, opt, std::nullopt, std::nullopt, {}, &bad), Error);
}
