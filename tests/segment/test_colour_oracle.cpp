#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "popslam/core/error.h"
#include "popslam/eval/segmentation_eval.h"
#include "popslam/segment/classical_segmenter.h"
#include "popslam/segment/colour_oracle.h"

using namespace popslam;

namespace {
const cv::Scalar kWall(205, 210, 215), kFloor(90, 100, 110), kDesk(40, 80, 140);

// Wall above row 300, floor below; seeded noise (sigma 4) keeps each
// surface within a few 8-bit units, i.e. one or two Lab bins of 32.
void wall_and_floor(cv::Mat& img, cv::Mat& gt) {
  img = cv::Mat(480, 640, CV_8UC3, kWall);
  img.rowRange(300, 480).setTo(kFloor);
  gt = cv::Mat(480, 640, CV_8UC1, cv::Scalar(0));
  gt.rowRange(300, 480).setTo(255);
}
void add_noise(cv::Mat& img) {
  cv::Mat noise(img.size(), CV_8UC3);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::NORMAL, 0, 4);
  img += noise;
}
// Pixels at least r from a label change (the 5x5 blur mixes 2 px).
cv::Mat away_from_borders(const cv::Mat& gt, int r) {
  cv::Mat e, d;
  cv::erode(gt, e, cv::Mat(), {-1, -1}, r);
  cv::dilate(gt, d, cv::Mat(), {-1, -1}, r);
  cv::Mat out = (e == 255) | (d == 0);
  return out;
}
}  // namespace

TEST(ColourOracle, SeparableColoursGiveTheLabelsAwayFromBorders) {
  cv::Mat img, gt;
  wall_and_floor(img, gt);
  add_noise(img);
  const cv::Mat pred = colour_oracle_mask(img, oracle_labels(gt), 32);
  const cv::Mat far = away_from_borders(gt, 3);
  cv::Mat wrong = (pred != gt) & far;
  EXPECT_EQ(cv::countNonZero(wrong), 0);
}

TEST(ColourOracle, AWallOfTheFloorsColourIsCalledFloor) {
  cv::Mat img, gt;
  wall_and_floor(img, gt);
  img(cv::Rect(20, 20, 100, 100)).setTo(kFloor);  // labelled wall
  const cv::Mat pred = colour_oracle_mask(img, oracle_labels(gt), 32);
  // The block's 10 000 px take the floor's bin (its 115 200 px outvote
  // them): IoU 115200 / 125200 = 0.920, up to the blurred rims (2 px either
  // side of the block's 400 px outline and of the 640 px boundary: 4160 px,
  // 0.033).
  EXPECT_NEAR(mask_iou(pred, gt), 115200.0 / 125200.0, 0.033);
  EXPECT_EQ(cv::countNonZero(pred(cv::Rect(25, 25, 90, 90))), 90 * 90);
}

TEST(ColourOracle, UnknownPixelsDoNotVote) {
  cv::Mat img, gt;
  wall_and_floor(img, gt);
  // A floor-coloured block larger than the floor, labelled wall: the bin
  // becomes "other" and the floor is lost.
  img.rowRange(0, 200).setTo(kFloor);
  cv::Mat pred = colour_oracle_mask(img, oracle_labels(gt), 32);
  EXPECT_EQ(cv::countNonZero(pred.rowRange(310, 480)), 0);
  // The same block unlabelled (no valid depth, say): the floor is back.
  cv::Mat valid(img.size(), CV_8UC1, cv::Scalar(255));
  valid.rowRange(0, 200).setTo(0);
  pred = colour_oracle_mask(img, oracle_labels(gt, valid), 32);
  EXPECT_EQ(cv::countNonZero(pred.rowRange(310, 480)), 170 * 640);
}

TEST(ColourOracle, BadInputThrows) {
  cv::Mat img, gt;
  wall_and_floor(img, gt);
  EXPECT_THROW(colour_oracle_mask(img, oracle_labels(gt), 1), Error);
  EXPECT_THROW(colour_oracle_mask(img, cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)), 32), Error);
  EXPECT_THROW(oracle_labels(gt, cv::Mat(10, 10, CV_8UC1)), Error);
  EXPECT_THROW(segment_floor_classical(img, {}, std::nullopt, std::nullopt, cv::Mat(10, 10, CV_8UC1)), Error);
}

// A desk fills the classical seed's bottom-centre band, so the seeded model
// calls the desk floor; given the GT labels as its colour models, the same
// DP finds the floor at both sides.
TEST(ClassicalOracle, GtColourModelsFindTheFloorTheSeedBandMisses) {
  cv::Mat img, gt;
  wall_and_floor(img, gt);
  img(cv::Rect(200, 250, 240, 230)).setTo(kDesk);
  gt(cv::Rect(200, 250, 240, 230)).setTo(0);
  add_noise(img);
  const ClassicalSegmenterOptions opt;
  const double seeded = mask_iou(segment_floor_classical(img, opt).mask, gt);
  const double oracle = mask_iou(segment_floor_classical(img, opt, std::nullopt, std::nullopt, oracle_labels(gt)).mask, gt);
  EXPECT_LT(seeded, 0.1);
  // Boundaries within 2 px along the floor's 760 px outline: 1520 of 72 000
  // floor pixels (0.021).
  EXPECT_GT(oracle, 0.97);
}

// What the issue-4 target (mean floor IoU >= 0.90) asks of colour on the real
// sets, at the oracles' most optimistic settings: the per-pixel colour oracle
// at 64 bins measured 0.975 (TUM cabinet), 0.682 (corridor samples), 0.643
// (ICL kt3); the classical model with GT colour models at 2-unit chroma bins
// (chroma_range 16) 0.967 / 0.793 / 0.694. Deterministic; the bounds keep the
// documented conclusion true (docs/popup.md, "Floor IoU: what colour
// allows"): colour separates the cabinet's floor, and neither the colour nor
// the classical model, told each image's own floor colours, reaches 0.90 on
// the corridors or on ICL.
TEST(ColourOracle, RealSetsWhereColourCannotReachTheTarget) {
  const auto colour = [](const SegmentationSample& s) { return colour_oracle_mask(s.bgr, oracle_labels(s.gt, s.valid)); };
  ClassicalSegmenterOptions fine;
  fine.chroma_range = 16;
  const auto classical = [&fine](const SegmentationSample& s) {
    return segment_floor_classical(s.bgr, fine, s.hints.camera, s.hints.T_world_cam, oracle_labels(s.gt, s.valid)).mask;
  };
  const auto tum = load_depth_gt_samples(POPSLAM_SHARED_DIR "/data/tum_fr3_cabinet_keyframes");
  EXPECT_GT(evaluate_segmentation(colour, tum).mean_iou, 0.95);
  const auto corridor = load_labelled_samples(POPSLAM_SHARED_DIR "/data/popup_corridor_samples");
  ASSERT_EQ(corridor.size(), 4u);
  EXPECT_LT(evaluate_segmentation(colour, corridor).mean_iou, 0.85);
  EXPECT_LT(evaluate_segmentation(classical, corridor).mean_iou, 0.85);
  const auto icl = load_depth_gt_samples(POPSLAM_SHARED_DIR "/data/icl_office_kt3");
  ASSERT_EQ(icl.size(), 100u);
  EXPECT_LT(evaluate_segmentation(colour, icl).mean_iou, 0.80);
  EXPECT_LT(evaluate_segmentation(classical, icl).mean_iou, 0.80);
}
