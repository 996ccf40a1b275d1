// eval/depth_metrics: depth error, coverage and plane normal matching.
#include <gtest/gtest.h>

#include <cmath>

#include "popslam/core/error.h"
#include "popslam/eval/depth_metrics.h"

namespace popslam {
namespace {

TEST(DepthMetrics, CountsErrorsOverTheEvaluatedLabelsOnly) {
  cv::Mat pred(2, 3, CV_32F, cv::Scalar(2.0f)), gt(2, 3, CV_32F, cv::Scalar(2.0f));
  cv::Mat lab(2, 3, CV_8U, cv::Scalar(1));
  gt.at<float>(0, 0) = 2.05f;  // within 0.1 m
  gt.at<float>(0, 1) = 2.5f;   // 0.5 m off
  gt.at<float>(0, 2) = 0.0f;   // GT missing: labelled but not compared
  lab.at<std::uint8_t>(1, 0) = 3;  // ceiling: not evaluated
  lab.at<std::uint8_t>(1, 1) = 0;  // unlabelled
  const auto s = depth_error_stats(pred, lab, gt, {1, 2});
  EXPECT_EQ(s.image_pixels, 6u);
  EXPECT_EQ(s.labelled, 4u);
  EXPECT_EQ(s.compared, 3u);
  EXPECT_NEAR(s.mean_abs_error(), (0.05 + 0.5 + 0.0) / 3, 1e-6);  // float inputs
  EXPECT_NEAR(s.fraction_within(), 2.0 / 3, 1e-12);
  EXPECT_NEAR(s.coverage(), 4.0 / 6, 1e-12);
  DepthErrorStats acc;
  acc.add(s);
  acc.add(s);
  EXPECT_NEAR(acc.mean_abs_error(), s.mean_abs_error(), 1e-12);
  EXPECT_THROW(depth_error_stats(pred, lab, cv::Mat(3, 3, CV_32F), {1}), Error);
}

TEST(DepthMetrics, MatchesEachPlaneToTheGtPlaneCoveringMostOfIt) {
  cv::Mat pi(10, 10, CV_16S, cv::Scalar(0)), gi(10, 10, CV_32S, cv::Scalar(1));
  pi(cv::Rect(0, 0, 10, 3)).setTo(1);   // plane 1: 30 px
  gi(cv::Rect(0, 0, 10, 2)).setTo(0);   // 20 of them on GT plane 0
  const std::vector<Eigen::Vector3d> pn{{0, 0, 1}, {0, std::sin(0.1), std::cos(0.1)}};
  const std::vector<Eigen::Vector3d> gn{{0, 0, -1}, {0, 0, 1}};  // sign-invariant
  const auto m = match_plane_normals(pi, pn, gi, gn, 5);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].gt_index, 1);
  EXPECT_NEAR(m[0].angle_deg, 0.0, 1e-9);
  EXPECT_EQ(m[1].gt_index, 0);
  EXPECT_EQ(m[1].overlap, 20);
  EXPECT_EQ(m[1].pred_pixels, 30);
  EXPECT_NEAR(m[1].angle_deg, 0.1 * 180 / M_PI, 1e-9);
  EXPECT_TRUE(match_plane_normals(pi, pn, gi, gn, 100).empty());  // overlaps below 100 px
}

TEST(DepthMetrics, GtPlaneCoveringLessThanHalfOfAPlaneIsNotItsPlane) {
  cv::Mat pi(10, 10, CV_16S, cv::Scalar(-1)), gi(10, 10, CV_32S, cv::Scalar(-1));
  pi(cv::Rect(0, 0, 10, 5)).setTo(0);  // plane 0: 50 px
  gi(cv::Rect(0, 0, 10, 2)).setTo(0);  // 20 on GT plane 0, 30 on no GT plane
  const std::vector<Eigen::Vector3d> pn{{0, 0, 1}}, gn{{0, 0, 1}};
  int low = 0;
  EXPECT_TRUE(match_plane_normals(pi, pn, gi, gn, 5, 0.5, &low).empty());  // 20 / 50 < 0.5
  EXPECT_EQ(low, 1);
  low = 0;
  EXPECT_EQ(match_plane_normals(pi, pn, gi, gn, 5, 0.4, &low).size(), 1u);  // 20 / 50 >= 0.4
  EXPECT_EQ(low, 0);
  EXPECT_EQ(match_plane_normals(pi, pn, gi, gn, 5, 0.0).size(), 1u);  // the largest-overlap rule alone
  EXPECT_THROW(match_plane_normals(pi, pn, gi, gn, 5, 1.5), Error);
}

}  // namespace
}  // namespace popslam
