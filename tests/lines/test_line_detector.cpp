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

class DetectLines : public ::testing::TestWithParam<LineMethod> {};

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

INSTANTIATE_TEST_SUITE_P(Methods, DetectLines, ::testing::Values(LineMethod::kLsd, LineMethod::kFld, LineMethod::kFldXimgproc));

TEST(DetectLines, RejectsBadOptionsAndTypes) {
  LineDetectorOptions opt;
  EXPECT_THROW(detect_lines(cv::Mat(10, 10, CV_32F, cv::Scalar(0)), {}), Error);
  opt.fld_canny_aperture = 0;  // an edge-map input: fld_ximgproc only
  EXPECT_THROW(detect_lines(synthetic_quad(), opt), Error);
  opt.method = LineMethod::kFldXimgproc;
  EXPECT_NO_THROW(detect_lines(synthetic_quad(), opt));
  opt = {};
  opt.fld_do_merge = true;  // fld_ximgproc only
  EXPECT_THROW(detect_lines(synthetic_quad(), opt), Error);
  opt = {};
  opt.fld_distance_threshold = 0;
  EXPECT_THROW(detect_lines(synthetic_quad(), opt), Error);
}

TEST(DetectLines, RealCorridorImage) {
  const cv::Mat img = cv::imread(POPSLAM_SHARED_DIR "/data/popup_corridor_samples/rgb_0115.png");
  ASSERT_FALSE(img.empty());
  for (const char* m : {"lsd", "fld", "fld_ximgproc"}) {
    LineDetectorOptions opt;
    opt.method = parse_enum<LineMethod>(m, "method");
    const LineSegments segs = detect_lines(img, opt);
    // A corridor image has tens of strong lines at least (doors, floor edges).
    EXPECT_GT(segs.size(), 20u) << m;
    for (const auto& s : segs) {
      EXPECT_GE(s.u_min(), -1.0);
      EXPECT_LE(s.u_max(), img.cols);
    }
  }
}

// FLD on exact geometry: every segment lies on a side of the quadrilateral
// and together they cover each side. Canny puts the anti-aliased 40 -> 200
// step's edge pixels within half a pixel of the true line; a short run on a
// shallow side's staircase is level and can sit a whole step (1 px) off at
// its far end: 1.5 px bounds the offset (measured 0.95). A chain is walked
// one way from its seed and ends where the heading turns 90 deg, so a side
// may come in pieces (the bottom side in three), and a run starts after its
// chain's first pixels round the corner: each side is covered to 90 % or
// more (measured 95-100 %).
TEST(FastLines, SegmentsLieOnTheSidesOfAQuadrilateralAndCoverThem) {
  const LineSegments segs = detect_lines(synthetic_quad());  // fld, the default
  const std::vector<Eigen::Vector2d> q{{100, 300}, {500, 260}, {520, 420}, {120, 440}};
  std::vector<double> covered(4, 0.0);
  for (const auto& s : segs) {
    int side = -1;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d a = q[k], b = q[(k + 1) % 4], d = (b - a).normalized(), n(-d.y(), d.x());
      if (std::abs(n.dot(s.p0 - a)) < 1.5 && std::abs(n.dot(s.p1 - a)) < 1.5) side = k;
    }
    ASSERT_GE(side, 0) << s.p0.transpose() << " - " << s.p1.transpose() << " is on no side";
    covered[side] += s.length();
  }
  for (int k = 0; k < 4; ++k) EXPECT_GT(covered[k], 0.9 * (q[(k + 1) % 4] - q[k]).norm()) << "side " << k;
}

// A circle has no straight run longer than the tolerance allows: it comes
// out as chords on it, at both ends and at the middle, where a chord is
// farthest from the arc. Bound: the run's pixels are within the tolerance
// (1.414 px) of the line they were tested against, Canny's pixels within
// 0.71 px (half a diagonal) of the circle, and the final refit moves the
// line by a fraction of a pixel: 2.5 px (measured 2.0).
TEST(FastLines, ACircleBecomesChordsOnIt) {
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(40));
  const Eigen::Vector2d c(320, 240);
  const double r = 150;
  cv::circle(img, {320, 240}, 150, cv::Scalar(200), cv::FILLED, cv::LINE_AA);
  const LineDetectorOptions opt;
  const LineSegments segs = detect_lines(img, opt);
  ASSERT_GT(segs.size(), 8u);
  const double tol = 2.5;
  double covered = 0;
  for (const auto& s : segs) {
    EXPECT_NEAR((s.p0 - c).norm(), r, tol);
    EXPECT_NEAR((s.p1 - c).norm(), r, tol);
    EXPECT_NEAR((0.5 * (s.p0 + s.p1) - c).norm(), r, tol);
    covered += s.length();
  }
  // Nearly all of the circumference is on some chord: a run ends where the
  // arc leaves the tolerance band and the next starts there (measured 98 %,
  // 21 chords).
  EXPECT_GT(covered, 0.9 * 2 * M_PI * r);
}

namespace {
// fld and fld_ximgproc give the same segments, in the same order and
// orientation (the SLAM figures depend on both), to float precision.
void expect_same_as_ximgproc(const cv::Mat& img, const cv::Rect& roi, double border_margin, const std::string& what) {
  LineDetectorOptions ours, theirs;
  theirs.method = LineMethod::kFldXimgproc;
  ours.border_margin = theirs.border_margin = border_margin;
  const LineSegments a = detect_lines(img, ours, roi), b = detect_lines(img, theirs, roi);
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_LT((a[i].p0 - b[i].p0).norm(), 1e-4) << what << " segment " << i;
    EXPECT_LT((a[i].p1 - b[i].p1).norm(), 1e-4) << what << " segment " << i;
  }
}
}  // namespace

// The detector written here reproduces ximgproc's FastLineDetector segment
// by segment, to float precision, on real images (it rounds the line fit
// as cv::fitLine does, so pixels right at the tolerance are judged alike).
// A difference means one of the two changed: the pop-up and SLAM figures
// were measured with these segments.
TEST(FastLines, SameSegmentsAsXimgprocOnRealImages) {
  std::vector<std::string> images;
  for (const char* id : {"0050", "0115", "0185", "0700"})
    images.push_back(std::string(POPSLAM_SHARED_DIR "/data/popup_corridor_samples/rgb_") + id + ".png");
  for (const char* id : {"0000", "0007", "0021", "0046"})
    images.push_back(std::string(POPSLAM_SHARED_DIR "/data/tum_fr3_cabinet_keyframes/raw_imgs/") + id + "_rgb_raw.jpg");
  for (const auto& path : images) {
    const cv::Mat img = cv::imread(path);
    ASSERT_FALSE(img.empty()) << path;
    expect_same_as_ximgproc(img, {}, LineDetectorOptions{}.border_margin, path);
  }
}

// The same agreement on images no dataset has: textured noise (many
// of short, branching chains), sub-images (a region of interest) and images
// too small for a segment. Sizes down to 1x1 must not crash either detector.
TEST(FastLines, SameSegmentsAsXimgprocOnNoiseRoisAndTinyImages) {
  cv::Mat noise(480, 640, CV_8UC1);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, noise, {0, 0}, 2.0);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  // No border filter of detect_lines: ximgproc's own 5 px rule is compared too.
  expect_same_as_ximgproc(noise, {}, 0, "noise");
  EXPECT_GT(detect_lines(noise).size(), 100u);  // the test has chains to compare
  expect_same_as_ximgproc(noise, {100, 50, 300, 200}, 0, "noise roi");
  expect_same_as_ximgproc(synthetic_quad(), {90, 250, 200, 100}, 0, "quad roi");
  for (const cv::Size s : {cv::Size(1, 1), cv::Size(3, 3), cv::Size(7, 7), cv::Size(640, 2), cv::Size(12, 40)}) {
    const cv::Mat tiny = noise(cv::Rect(0, 0, s.width, s.height)).clone();
    expect_same_as_ximgproc(tiny, {}, 0, std::to_string(s.width) + "x" + std::to_string(s.height));
  }
}
