#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "popslam/core/error.h"
#include "popslam/lines/line_detector.h"

using namespace popslam;

TEST(LineSegment, AngleFoldsToPlusMinus90) {
  EXPECT_NEAR((LineSegment{{0, 0}, {10, 0}}).angle_deg(), 0.0, 1e-12);
  EXPECT_NEAR((LineSegment{{10, 0}, {0, 0}}).angle_deg(), 0.0, 1e-12);  // direction ignored
  EXPECT_NEAR((LineSegment{{0, 0}, {10, 10}}).angle_deg(), 45.0, 1e-12);
  EXPECT_NEAR((LineSegment{{10, 10}, {0, 0}}).angle_deg(), 45.0, 1e-12);
  EXPECT_NEAR((LineSegment{{0, 10}, {10, 0}}).angle_deg(), -45.0, 1e-12);
  EXPECT_NEAR(std::abs((LineSegment{{0, 0}, {0, 5}}).angle_deg()), 90.0, 1e-12);
}

namespace {
// A grey quadrilateral well inside a 640x480 black image: 4 strong edges.
cv::Mat synthetic_quad() {
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(40));
  std::vector<cv::Point> q{{100, 300}, {500, 260}, {520, 420}, {120, 440}};
  cv::fillConvexPoly(img, q, cv::Scalar(200), cv::LINE_AA);
  return img;
}
}  // namespace

class DetectLines : public ::testing::TestWithParam<std::string> {};

TEST_P(DetectLines, FindsTheEdgesOfAQuadrilateral) {
  LineDetectorOptions opt;
  opt.method = GetParam();
  const LineSegments segs = detect_lines(synthetic_quad(), opt);
  ASSERT_FALSE(segs.empty());
  // The top edge (100,300)-(500,260) must be found as long segments lying on
  // it: within 2 px (anti-aliased edge, detector sub-pixel noise).
  double on_top = 0;
  const Eigen::Vector2d a(100, 300), b(500, 260);
  const Eigen::Vector2d n = Eigen::Vector2d(-(b - a).y(), (b - a).x()).normalized();
  for (const auto& s : segs)
    if (std::abs(n.dot(s.p0 - a)) < 2 && std::abs(n.dot(s.p1 - a)) < 2) on_top += s.length();
  EXPECT_GT(on_top, 0.8 * (b - a).norm());
  for (const auto& s : segs) {
    EXPECT_TRUE(s.p0.allFinite() && s.p1.allFinite());
    EXPECT_GT(s.length(), 0);
  }
}

TEST_P(DetectLines, BlankImageGivesNoLines) {
  LineDetectorOptions opt;
  opt.method = GetParam();
  EXPECT_TRUE(detect_lines(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)), opt).empty());
  EXPECT_TRUE(detect_lines(cv::Mat(), opt).empty());
}

TEST_P(DetectLines, DropsSegmentsHuggingTheBorder) {
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(40));
  cv::rectangle(img, {0, 0}, {639, 7}, cv::Scalar(220), cv::FILLED);  // edge at y = 7.5
  LineDetectorOptions opt;
  opt.method = GetParam();
  for (const auto& s : detect_lines(img, opt)) ADD_FAILURE() << s.p0.transpose() << " " << s.p1.transpose();
  opt.border_margin = 0;  // without the filter the border line is found
  EXPECT_FALSE(detect_lines(img, opt).empty());
}

INSTANTIATE_TEST_SUITE_P(Methods, DetectLines, ::testing::Values("lsd", "fld"));

TEST(DetectLines, RejectsBadOptionsAndTypes) {
  LineDetectorOptions opt;
  opt.method = "hough";
  EXPECT_THROW(detect_lines(synthetic_quad(), opt), Error);
  EXPECT_THROW(detect_lines(cv::Mat(10, 10, CV_32F, cv::Scalar(0)), {}), Error);
}

TEST(DetectLines, RealCorridorImage) {
  const cv::Mat img = cv::imread(POPSLAM_SHARED_DIR "/data/popup_corridor_samples/rgb_0115.png");
  ASSERT_FALSE(img.empty());
  for (const char* m : {"lsd", "fld"}) {
    LineDetectorOptions opt;
    opt.method = m;
    const LineSegments segs = detect_lines(img, opt);
    // A corridor image has tens of strong lines at least (doors, floor edges).
    EXPECT_GT(segs.size(), 20u) << m;
    for (const auto& s : segs) {
      EXPECT_GE(s.u_min(), -1.0);
      EXPECT_LE(s.u_max(), img.cols);
    }
  }
}
