// Scoring ground segmentation (eval/segmentation_eval.h): mask IoU, the
// summary of a set and the datasets it reads.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <vector>

#include "popslam/core/error.h"
#include "popslam/eval/segmentation_eval.h"
#include "popslam/segment/classical_segmenter.h"

using namespace popslam;

TEST(MaskIou, HandMadeMasks) {
  cv::Mat a(10, 10, CV_8UC1, cv::Scalar(0)), b = a.clone();
  a(cv::Rect(0, 0, 5, 10)) = 255;  // 50 px
  b(cv::Rect(0, 0, 10, 5)) = 255;  // 50 px, 25 shared
  double p = 0, r = 0;
  EXPECT_DOUBLE_EQ(mask_iou(a, b, {}, &p, &r), 25.0 / 75.0);
  EXPECT_DOUBLE_EQ(p, 0.5);
  EXPECT_DOUBLE_EQ(r, 0.5);
  cv::Mat valid(10, 10, CV_8UC1, cv::Scalar(0));
  valid(cv::Rect(0, 0, 5, 5)) = 255;  // only the shared quarter is scored
  EXPECT_DOUBLE_EQ(mask_iou(a, b, valid), 1.0);
  EXPECT_DOUBLE_EQ(mask_iou(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)), cv::Mat(10, 10, CV_8UC1, cv::Scalar(0))), 1.0);
}

TEST(SegmentationDataset, LabelledFolderGetsCameraWhereSizesMatch) {
  SegmentDatasetOptions o;
  o.camera = "tum-fr3";  // 640x480: fits rgb_0115/0185/0700, not rgb_0050 (640x512)
  o.level_height = 1.0;
  const auto s = load_segmentation_dataset(POPSLAM_SHARED_DIR "/data/popup_corridor_samples", o);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_FALSE(s[0].hints.camera);
  EXPECT_FALSE(s[0].hints.T_world_cam);
  for (size_t i = 1; i < 4; ++i) {
    ASSERT_TRUE(s[i].hints.camera);
    ASSERT_TRUE(s[i].hints.T_world_cam);
    EXPECT_DOUBLE_EQ(s[i].hints.T_world_cam->translation().z(), 1.0);
    // Level camera: the horizon is the row through cy.
    const auto h = floor_horizon_rows(*s[i].hints.camera, *s[i].hints.T_world_cam, 640, 480);
    ASSERT_TRUE(h);
    EXPECT_NEAR((*h)[320], s[i].hints.camera->cy(), 1e-9);
  }
  o.level_height = 0;
  o.camera.clear();
  EXPECT_FALSE(load_segmentation_dataset(POPSLAM_SHARED_DIR "/data/popup_corridor_samples", o)[1].hints.camera);
  EXPECT_THROW(load_segmentation_dataset("/nonexistent/popslam", o), InputError);
}

TEST(SegmentationScore, SummarizeSubsets) {
  std::vector<FrameSegmentationScore> f(4);
  const double iou[] = {0.2, 0.9, 0.5, 0.7};
  for (int i = 0; i < 4; ++i) f[i].iou = iou[i], f[i].precision = 1, f[i].recall = iou[i], f[i].ok = i != 3;
  const SegmentationScore all = summarize_segmentation(f);
  EXPECT_NEAR(all.mean_iou, 0.575, 1e-12);
  EXPECT_NEAR(all.median_iou, 0.7, 1e-12);  // upper median of 4
  EXPECT_NEAR(all.min_iou, 0.2, 1e-12);
  EXPECT_EQ(all.n_failed, 1);
  const SegmentationScore even = summarize_segmentation(f, "even", [](size_t i) { return i % 2 == 0; });
  ASSERT_EQ(even.frames.size(), 2u);
  EXPECT_NEAR(even.mean_iou, 0.35, 1e-12);
  EXPECT_EQ(even.n_failed, 0);
  EXPECT_EQ(summarize_segmentation({}).frames.size(), 0u);
}
