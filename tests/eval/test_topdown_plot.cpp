// render_topdown (pipeline/topdown_plot.h) on trajectories a broken run or a
// GT in another frame can give: far (1e20 m), infinite or NaN positions and a
// far wall must neither hang nor blow up the plot; the near poses still show.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <future>
#include <limits>
#include <memory>
#include <thread>

#include "popslam/pipeline/topdown_plot.h"

namespace popslam {
namespace {

Trajectory line_trajectory(int n, const Eigen::Vector3d& offset) {
  Trajectory t;
  for (int k = 0; k < n; ++k) t.push_back({0.1 * k, SE3(Eigen::Quaterniond::Identity(), offset + Eigen::Vector3d(0.2 * k, 0.1 * k, 1.0))});
  return t;
}

// Red estimate pixels (BGR 0, 0, 220 anti-aliased on white).
int red_pixels(const cv::Mat& img) {
  int n = 0;
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u) {
      const cv::Vec3b p = img.at<cv::Vec3b>(v, u);
      n += p[2] > 150 && p[0] < 100 && p[1] < 100;
    }
  return n;
}

// Runs render_topdown off the test thread: a hang fails the test (and ends
// the process, as the stuck thread cannot be stopped) instead of blocking ctest.
TopdownPlot render_or_fail(const Trajectory& est, const Trajectory& gt, const std::vector<Landmark>& walls) {
  auto done = std::make_shared<std::promise<TopdownPlot>>();
  std::future<TopdownPlot> f = done->get_future();
  std::thread([done, est, gt, walls] { done->set_value(render_topdown(est, gt, walls)); }).detach();
  if (f.wait_for(std::chrono::seconds(60)) != std::future_status::ready) {
    ADD_FAILURE() << "render_topdown did not return within 60 s";
    std::_Exit(1);
  }
  return f.get();
}

TEST(Topdown, FarAndNonFiniteCoordinatesAreSkippedNotHung) {
  const Trajectory est = line_trajectory(20, Eigen::Vector3d::Zero());
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  Trajectory gt = line_trajectory(20, Eigen::Vector3d(1e20, 1e20, 0));  // GT in another frame
  gt[3].T_world_cam.translation().x() = nan;
  gt[4].T_world_cam.translation().y() = inf;
  Landmark wall;
  wall.id = 1;
  wall.label = PlaneLabel::kWall;
  wall.plane_world = Plane(Eigen::Vector3d::UnitX(), -1e20);
  wall.polygon_world = {{1e20, -1, 0}, {1e20, 1, 0}, {1e20, 1, 2}};
  const TopdownPlot plot = render_or_fail(est, gt, {wall});
  ASSERT_FALSE(plot.image.empty());
  EXPECT_EQ(plot.image.type(), CV_8UC3);
  EXPECT_LE(std::max(plot.image.cols, plot.image.rows), 800 + 24);
  // The extent is the estimate's (about 3.8 x 1.9 m), not 1e20 m.
  EXPECT_GT(plot.px_per_m, 50);
  EXPECT_GT(red_pixels(plot.image), 100);
}

TEST(Topdown, OnlyFarPosesGiveAnEmptyPlot) {
  const Trajectory far = line_trajectory(10, Eigen::Vector3d(-3e7, 5e9, 0));
  const TopdownPlot plot = render_or_fail(far, far, {});
  ASSERT_FALSE(plot.image.empty());
  EXPECT_EQ(red_pixels(plot.image), 0);
}

// Poses up to 1e6 m away are drawn: the 1 m grid gets coarser, it must not
// turn into millions of lines.
TEST(Topdown, LargeButFiniteExtentStillDraws) {
  Trajectory est = line_trajectory(10, Eigen::Vector3d::Zero());
  est.push_back({5.0, SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(9e5, -9e5, 1))});
  const auto t0 = std::chrono::steady_clock::now();
  const TopdownPlot plot = render_or_fail(est, {}, {});
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  ASSERT_FALSE(plot.image.empty());
  EXPECT_GT(red_pixels(plot.image), 100);
}

}  // namespace
}  // namespace popslam
