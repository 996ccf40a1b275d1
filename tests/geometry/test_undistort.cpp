#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

#include "popslam/core/error.h"
#include "popslam/geometry/undistort.h"

namespace popslam {

namespace {

constexpr double kSquare = 0.1;  // checker square side in normalised image units

// Checkerboard on the normalised (undistorted) image plane as seen by cam,
// 4x4 supersampled so edges are located to a small fraction of a pixel.
cv::Mat render_checkerboard(const Camera& cam) {
  cv::Mat img(cam.height(), cam.width(), CV_8UC1);
  for (int v = 0; v < cam.height(); ++v)
    for (int u = 0; u < cam.width(); ++u) {
      int white = 0;
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) {
          const Eigen::Vector3d r = cam.ray(Eigen::Vector2d(u - 0.375 + 0.25 * a, v - 0.375 + 0.25 * b));
          white += (static_cast<long>(std::floor(r.x() / kSquare)) + static_cast<long>(std::floor(r.y() / kSquare))) & 1;
        }
      img.at<uint8_t>(v, u) = static_cast<uint8_t>(std::lround(255.0 * white / 16));
    }
  return img;
}

struct LineFit {
  int rows = 0;
  double max_residual = 0;  // px, from the least-squares line u = a v + b
  double rms_residual = 0;
  double mean_u = 0;
};

// Tracks the image of the vertical board edge x = x_edge row by row (sub-pixel
// 50 % crossing), skipping rows within 2 px of a horizontal edge (corners),
// and fits a straight line to it.
LineFit fit_edge(const cv::Mat& img, const Camera& cam, double x_edge) {
  std::vector<double> us, vs;
  double guess = cam.project(Eigen::Vector3d(x_edge, 0, 1))->x();
  for (int v = cam.height() / 2, dir = 1, pass = 0; pass < 2;) {
    double best = -1;
    for (int c = static_cast<int>(guess) - 4; c <= static_cast<int>(guess) + 4; ++c) {
      if (c < 0 || c + 1 >= img.cols) continue;
      const double a = img.at<uint8_t>(v, c) - 127.5, b = img.at<uint8_t>(v, c + 1) - 127.5;
      if (a * b <= 0 && a != b) {
        const double u = c + a / (a - b);
        if (best < 0 || std::abs(u - guess) < std::abs(best - guess)) best = u;
      }
    }
    if (best >= 0) {
      guess = best;
      const double y = cam.ray(Eigen::Vector2d(best, v)).y() / kSquare;
      const double margin = 2.0 / std::abs(cam.fy()) / kSquare;
      if (std::abs(y - std::round(y)) > margin) {
        us.push_back(best);
        vs.push_back(v);
      }
    }
    v += dir;
    if (v < 2 || v >= cam.height() - 2) {
      v = cam.height() / 2 - 1, dir = -1, ++pass;
      guess = cam.project(Eigen::Vector3d(x_edge, 0, 1))->x();
    }
  }
  LineFit fit;
  fit.rows = static_cast<int>(us.size());
  if (fit.rows < 2) return fit;
  Eigen::MatrixXd A(fit.rows, 2);
  Eigen::VectorXd y(fit.rows);
  for (int i = 0; i < fit.rows; ++i) {
    A(i, 0) = vs[i];
    A(i, 1) = 1.0;
    y(i) = us[i];
  }
  const Eigen::Vector2d ab = (A.transpose() * A).ldlt().solve(A.transpose() * y);
  fit.max_residual = (A * ab - y).cwiseAbs().maxCoeff();
  fit.rms_residual = std::sqrt((A * ab - y).squaredNorm() / fit.rows);
  fit.mean_u = y.mean();
  return fit;
}

// Strong barrel lens: ~20 px displacement at the image corners.
Camera barrel() { return Camera(300.0, 300.0, 160.0, 120.0, 320, 240, {-0.3, 0.1, 0.001, -0.002, 0.0}); }

}  // namespace

TEST(Undistort, StraightensCheckerboardEdges) {
  const Camera cam = barrel();
  const cv::Mat distorted = render_checkerboard(cam);
  const cv::Mat straight = undistort_image(distorted, cam);
  ASSERT_EQ(straight.size(), distorted.size());
  ASSERT_EQ(straight.type(), distorted.type());
  const Camera pin = cam.undistorted();
  const cv::Mat truth = render_checkerboard(pin);
  for (double x_edge : {-0.4, -0.2, 0.3}) {
    // The measurement itself is exact on a direct pinhole rendering (only the
    // 1/16 coverage steps of the supersampling remain).
    const LineFit t = fit_edge(truth, pin, x_edge);
    EXPECT_LT(t.max_residual, 0.02);
    EXPECT_NEAR(t.mean_u, pin.fx() * x_edge + pin.cx(), 0.02);
  }
  for (double x_edge : {-0.4, -0.2, 0.3}) {
    const LineFit before = fit_edge(distorted, cam, x_edge);
    const LineFit after = fit_edge(straight, pin, x_edge);
    std::printf("edge x=%+.1f: residual to a line (rms/max) distorted %.3f/%.3f px (%d rows), undistorted %.3f/%.3f px (%d rows)\n",
                x_edge, before.rms_residual, before.max_residual, before.rows, after.rms_residual, after.max_residual,
                after.rows);
    ASSERT_GT(after.rows, 150);
    // Bilinear remap re-interpolates the already piecewise-linear edge profile,
    // which moves a 50 % crossing by up to ~0.25 px depending on the sampling
    // phase (measured: rms 0.10-0.11, max 0.22-0.24 px); rms 0.15 / max 0.4
    // leave room for that while 1/10 of the input's curvature would fail.
    EXPECT_LT(after.rms_residual, 0.15);
    EXPECT_LT(after.max_residual, 0.4);
    // Where the pinhole model puts the edge: fx x + cx.
    EXPECT_NEAR(after.mean_u, pin.fx() * x_edge + pin.cx(), 0.15);
  }
  // The test means something only if the input edge was visibly curved.
  EXPECT_GT(fit_edge(distorted, cam, -0.4).rms_residual, 1.0);
  EXPECT_GT(fit_edge(distorted, cam, -0.4).max_residual, 3.0);
}

TEST(Undistort, MatchesDirectPinholeRendering) {
  const Camera cam = barrel();
  const cv::Mat straight = undistort_image(render_checkerboard(cam), cam);
  const cv::Mat truth = render_checkerboard(cam.undistorted());
  cv::Mat diff;
  cv::absdiff(straight, truth, diff);
  // Resampling only blurs edges (~1/30 of the pixels lie on one, off by < 128):
  // the mean difference stays a few grey levels.
  const double mean = cv::mean(diff)[0];
  std::printf("mean |undistort_image - pinhole rendering| = %.3f grey levels\n", mean);
  EXPECT_LT(mean, 4.0);
}

// fy < 0 (ICL style) describes the same pixel mapping as its
// flip_y_convention() twin, so both must undistort an image identically.
TEST(Undistort, NegativeFyAgreesWithFlippedCamera) {
  const Camera b = barrel();
  const Camera neg(b.fx(), -b.fy(), b.cx(), b.cy(), b.width(), b.height(), b.distortion());
  const cv::Mat img = render_checkerboard(neg);
  const cv::Mat a = undistort_image(img, neg), c = undistort_image(img, neg.flip_y_convention());
  cv::Mat diff;
  cv::absdiff(a, c, diff);
  // Float maps equal up to rounding; a 1/32 px remap cell flip on an edge
  // changes one pixel by a few grey levels at most.
  EXPECT_LT(cv::mean(diff)[0], 0.05);
  EXPECT_LE(cv::norm(diff, cv::NORM_INF), 16.0);
  // And the result is straight: the edge x = -0.4 of the neg camera.
  const LineFit fit = fit_edge(a, neg.undistorted(), -0.4);
  EXPECT_GT(fit.rows, 150);
  EXPECT_LT(fit.rms_residual, 0.15);
}

TEST(Undistort, NoDistortionIsCopyAndBadInputThrows) {
  const Camera pin(300.0, 300.0, 160.0, 120.0, 320, 240);
  const cv::Mat img = render_checkerboard(pin);
  const cv::Mat out = undistort_image(img, pin);
  EXPECT_EQ(cv::norm(out, img, cv::NORM_INF), 0.0);
  EXPECT_NE(out.data, img.data);  // a copy, not a view
  EXPECT_THROW(undistort_image(cv::Mat(100, 100, CV_8UC1, cv::Scalar(0)), barrel()), InputError);
  EXPECT_THROW(undistort_image(cv::Mat(), barrel()), InputError);
  EXPECT_THROW(undistort_image(img, Camera(0.0, 300.0, 160.0, 120.0, 320, 240)), InputError);
  // Colour images keep their channels.
  cv::Mat color;
  cv::merge(std::vector<cv::Mat>{img, img, img}, color);
  const cv::Mat out3 = undistort_image(color, barrel());
  EXPECT_EQ(out3.type(), CV_8UC3);
}

}  // namespace popslam
